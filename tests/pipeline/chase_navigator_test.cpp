#include <cinechaser/core/Options.h>
#include <cinechaser/pipeline/ChaseNavigator.h>
#include <cinechaser/pipeline/SimulatedVehicle.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

using State = ChaseNavigator::State;

constexpr double kDt = 0.05;         // [s] navigation period of the tests
constexpr double kStateTol = 1e-9;   // [m, m/s] reference continuity at suspend/resume
constexpr double kRestSpeed = 1e-9;  // [m/s] "stopped"
constexpr double kTimeTol = 1e-9;    // [s]

// 24 m x 10 m x 4 m: a floor and one block south of the target's street (y = 0).
struct Map {
  OccupancyGrid grid;
  Esdf phi;
  Map() {
    grid = OccupancyGrid(GridGeometry::covering({-4, -5, -0.2}, {20, 5, 4}, 0.1));
    const GridGeometry& g = grid.geometry();
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const auto c = g.cellCenter(i, j, k);
          if (c.z < 0 || (c.x > 4 && c.x < 7 && c.y > -4 && c.y < -1.5 && c.z < 2.0))
            grid.setCell(i, j, k, OccupancyGrid::kOccupied);
        }
    phi = Esdf::compute(grid);
  }
};
const Map& map() {
  static const Map m;
  return m;
}

// A drone that tracks its reference perfectly, with switchable faults.
ChaserState startState() {
  ChaserState s;
  s.position = {-2.5, 0, 1.5};
  return s;
}

// A drone on its reference (SimulatedVehicle), with injectable faults and command counts.
struct MockDrone : SimulatedVehicle {
  MockDrone() : SimulatedVehicle(timestampFromSeconds(2000.0), startState()) {}
  bool fail_state = false, reject_commands = false;
  double pose_delay = 0;   // [s] age of the reported pose
  double pose_offset = 0;  // [m] error of the reported pose along x
  int references = 0, setpoints = 0, stops = 0, emergencies = 0;
  ChaserState last_setpoint;
  bool getCurrentPoseAndTwist(mrpt::poses::CPose3D& pose, mrpt::math::TTwist3D& twist,
                              Timestamp& t) override {
    if (fail_state) return false;
    SimulatedVehicle::getCurrentPoseAndTwist(pose, twist, t);
    pose.x_incr(pose_offset);
    t = addSeconds(t, -pose_delay);
    return true;
  }
  bool sendReference(const ReferencePlan& p) override {
    ++references;
    if (!reject_commands) SimulatedVehicle::sendReference(p);
    return !reject_commands;
  }
  bool sendSetpoint(const ChaserState& s, Timestamp) override {
    ++setpoints;
    last_setpoint = s;
    SimulatedVehicle::sendReference(
        ReferencePlan::hover(navigationTime(), s));  // it is where it was told to be
    return !reject_commands;
  }
  bool stop(const ReferencePlan& braking) override {
    ++stops;
    SimulatedVehicle::stop(braking);
    return !reject_commands;
  }
  bool emergencyStop() override {
    ++emergencies;
    return SimulatedVehicle::emergencyStop();
  }
};

// Records every event as a name, with its time.
struct Recorder : ChaseEventListener {
  std::vector<std::string> names;
  std::vector<Timestamp> times;
  void add(Timestamp t, const std::string& n) {
    times.push_back(t);
    names.push_back(n);
  }
  void onChaseStarted(Timestamp t) override { add(t, "started"); }
  void onChaseEnded(Timestamp t, ChaseEndReason r) override {
    add(t, std::string("ended:") + toString(r));
  }
  void onViaPointReached(Timestamp t, std::size_t i) override { add(t, "via" + std::to_string(i)); }
  void onTargetLost(Timestamp t) override { add(t, "lost"); }
  void onTargetReacquired(Timestamp t) override { add(t, "reacquired"); }
  void onReplanFailed(Timestamp t, ReplanStatus, const std::string&) override {
    add(t, "replan_failed");
  }
  void onFallbackEngaged(Timestamp t, StepReport::Fallback f, const std::string&) override {
    add(t, std::string("fallback:") + toString(f));
  }
  // Only the events named in `keep`, in order.
  std::vector<std::string> only(const std::vector<std::string>& keep) const {
    std::vector<std::string> out;
    for (const auto& n : names)
      for (const auto& k : keep)
        if (n == k) out.push_back(n);
    return out;
  }
};

ChaseOptions chaseOptions() {
  ChaseOptions o;
  o.prediction.planar = true;
  o.preplanner.elevation_max = 40 * M_PI / 180;
  o.preplanner.keep_graph = false;
  o.preplanner.max_altitude = 3.5;
  o.pipeline.target_lost_timeout = 1.0;
  // Wall-clock budgets make results depend on the machine (sanitizers, load); tests that
  // exercise the budget turn it back on.
  o.pipeline.enforce_time_budget = false;
  return o;
}

const std::vector<mrpt::math::TPoint3D> kVia = {{4, 0, 0.3}, {9, 0, 0.3}};

// The target walks along +x at 0.5 m/s from (0, 0) and stops at x = 10.
mrpt::math::TPoint3D targetAt(double t) { return {std::min(0.5 * t, 10.0), 0.0, 0.3}; }

struct Rig {
  FixedObstacles obstacles{map().phi, map().phi};
  ObservationQueue queue;
  MockDrone drone;
  Recorder events;
  ChaseNavigator nav{drone, obstacles, queue};
  Timestamp start = drone.navigationTime();
  double t = 0;                                     // [s] since start
  std::vector<std::pair<double, double>> dropouts;  // no observation in [a, b)

  explicit Rig(NavigatorOptions nopts = {}) {
    nav.setOptions(chaseOptions(), nopts);
    nav.setEventListener(&events);
  }
  Timestamp now() { return drone.navigationTime(); }
  // Advances the clock by one period, observes the target and steps the navigator.
  void step() {
    t += kDt;
    const Timestamp now = addSeconds(start, t);
    drone.setTime(now);
    drone.track(now, kDt);
    bool drop = false;
    for (const auto& [a, b] : dropouts) drop = drop || (t >= a && t < b);
    if (!drop) queue.push({now, targetAt(t)});
    nav.navigationStep();
  }
  void runUntil(double t_end, const std::function<bool()>& stop = {}) {
    while (t < t_end - 1e-9) {
      step();
      if (stop && stop()) return;
    }
  }
  double clearance() {
    const auto p = drone.plan().stateAt(now()).position;
    return map().phi.distance({p.x(), p.y(), p.z()});
  }
};

void expectIllegal(const std::function<void()>& f, const std::string& command, State s) {
  try {
    f();
    FAIL() << command << " accepted in state " << toString(s);
  } catch (const IllegalTransition& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(command), std::string::npos) << what;
    EXPECT_NE(what.find(toString(s)), std::string::npos) << what;
  }
}

TEST(ChaseNavigator, CommandsBeforeInitializeAreRejected) {
  Rig r;
  EXPECT_FALSE(r.nav.initialized());
  expectIllegal([&] { r.nav.startChase(kVia); }, "startChase", State::kIdle);
  EXPECT_THROW(r.nav.navigationStep(), IllegalTransition);
  EXPECT_THROW(r.nav.cancel(), IllegalTransition);
  EXPECT_EQ(r.nav.state(), State::kIdle);
  EXPECT_EQ(r.drone.references, 0);
}

TEST(ChaseNavigator, EveryLegalTransition) {
  NavigatorOptions no;
  no.finish_delay = 0.0;
  Rig r(no);
  r.nav.initialize();                   // IDLE -> IDLE (initialized)
  ASSERT_TRUE(r.nav.startChase(kVia));  // IDLE -> CHASING
  EXPECT_EQ(r.nav.state(), State::kChasing);
  r.runUntil(2.0);
  r.nav.suspend();  // CHASING -> SUSPENDED
  EXPECT_EQ(r.nav.state(), State::kSuspended);
  r.runUntil(2.5);
  r.nav.resume();  // SUSPENDED -> CHASING
  EXPECT_EQ(r.nav.state(), State::kChasing);
  r.nav.cancel();  // CHASING -> IDLE
  EXPECT_EQ(r.nav.state(), State::kIdle);
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.nav.suspend();
  r.nav.cancel();  // SUSPENDED -> IDLE
  EXPECT_EQ(r.nav.state(), State::kIdle);
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.runUntil(30.0,
             [&] { return r.nav.state() != State::kChasing; });  // CHASING -> IDLE (completed)
  EXPECT_EQ(r.nav.state(), State::kIdle);
  EXPECT_EQ(r.nav.viaPointsReached(), kVia.size());
  EXPECT_EQ(r.events.names.back(), "ended:completed");
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.drone.fail_state = true;
  r.step();  // CHASING -> ERROR
  EXPECT_EQ(r.nav.state(), State::kError);
  EXPECT_EQ(r.nav.errorReason().code, ChaseNavigator::ErrorCode::kVehicleState);
  r.nav.resetError();  // ERROR -> IDLE
  EXPECT_EQ(r.nav.state(), State::kIdle);
  EXPECT_EQ(r.nav.errorReason().code, ChaseNavigator::ErrorCode::kNone);
  r.drone.fail_state = false;
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.nav.suspend();
  r.drone.fail_state = true;
  r.step();  // SUSPENDED -> ERROR
  EXPECT_EQ(r.nav.state(), State::kError);
  r.nav.resetError();
  r.nav.initialize();  // re-initialize in IDLE
  EXPECT_EQ(r.nav.state(), State::kIdle);
}

TEST(ChaseNavigator, IllegalTransitionsAreRejectedAndLeaveTheStateUnchanged) {
  Rig r;
  r.nav.initialize();
  const ChaseOptions co = chaseOptions();
  const NavigatorOptions no;
  const std::vector<std::pair<std::string, std::function<void()>>> commands = {
      {"initialize", [&] { r.nav.initialize(); }},
      {"startChase", [&] { r.nav.startChase(kVia); }},
      {"suspend", [&] { r.nav.suspend(); }},
      {"resume", [&] { r.nav.resume(); }},
      {"cancel", [&] { r.nav.cancel(); }},
      {"resetError", [&] { r.nav.resetError(); }},
      {"setOptions", [&] { r.nav.setOptions(co, no); }}};
  const std::map<State, std::vector<std::string>> legal = {
      {State::kIdle, {"initialize", "startChase", "setOptions"}},
      {State::kChasing, {"suspend", "cancel"}},
      {State::kSuspended, {"resume", "cancel"}},
      {State::kError, {"resetError"}}};
  const auto enter = [&](State s) {
    if (r.nav.state() != State::kIdle) {
      if (r.nav.state() == State::kError)
        r.nav.resetError();
      else
        r.nav.cancel();
    }
    r.drone.fail_state = false;
    if (s == State::kIdle) return;
    ASSERT_TRUE(r.nav.startChase(kVia));
    if (s == State::kSuspended) r.nav.suspend();
    if (s == State::kError) {
      r.drone.fail_state = true;
      r.step();
    }
    ASSERT_EQ(r.nav.state(), s);
  };
  for (const auto& [s, ok] : legal) {
    for (const auto& [name, cmd] : commands) {
      if (std::find(ok.begin(), ok.end(), name) != ok.end()) continue;
      enter(s);
      const int refs = r.drone.references, stops = r.drone.stops;
      expectIllegal(cmd, name, s);
      EXPECT_EQ(r.nav.state(), s) << name;
      EXPECT_EQ(r.drone.references, refs) << name;
      EXPECT_EQ(r.drone.stops, stops) << name;
    }
  }
  enter(State::kIdle);
  mrpt::config::CConfigFileMemory cfg;
  cfg.write("navigator", "finish_dela", "1");  // a typo
  EXPECT_THROW(r.nav.loadConfigFile(cfg), ConfigError);
  mrpt::config::CConfigFileMemory unknown_mode;
  unknown_mode.write("navigator", "command_mode", "velocity");  // not a choice
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] { r.nav.loadConfigFile(unknown_mode); },
      {"[navigator] command_mode = velocity: must be one of trajectory | setpoint"}));
  NavigatorOptions bad;
  bad.max_pose_age = 0;
  EXPECT_THROW(r.nav.setOptions(co, bad), ConfigError);
}

TEST(ChaseNavigator, EventsInOrderDuringAChase) {
  NavigatorOptions no;
  no.finish_delay = 0.5;
  Rig r(no);
  r.dropouts = {{10.0, 12.5}};  // between the via-points (x = 4 at 8 s, x = 9 at 18 s)
  r.nav.initialize();
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.runUntil(40.0, [&] { return r.nav.state() != State::kChasing; });
  ASSERT_EQ(r.nav.state(), State::kIdle);
  const std::vector<std::string> expected = {"started",    "via0", "lost",
                                             "reacquired", "via1", "ended:completed"};
  EXPECT_EQ(r.events.only(expected), expected);
  for (std::size_t i = 1; i < r.events.times.size(); ++i)
    EXPECT_LE(r.events.times[i - 1], r.events.times[i]);
  // Times: lost one timeout after the last observation before the dropout, re-acquired at its end,
  // ended finish_delay after the final via-point.
  const auto at = [&](const std::string& n) {
    for (std::size_t i = 0; i < r.events.names.size(); ++i)
      if (r.events.names[i] == n) return secondsBetween(r.start, r.events.times[i]);
    return -1.0;
  };
  EXPECT_GT(at("lost"), 10.0 + chaseOptions().pipeline.target_lost_timeout - kDt - kTimeTol);
  EXPECT_LT(at("lost"), 10.0 + chaseOptions().pipeline.target_lost_timeout + kDt + kTimeTol);
  EXPECT_NEAR(at("reacquired"), 12.5, kDt + kTimeTol);
  EXPECT_GE(at("ended:completed") - at("via1"), no.finish_delay - kTimeTol);
  EXPECT_LT(at("ended:completed") - at("via1"), no.finish_delay + kDt + kTimeTol);
  // The target reached each via-point when the event fired (within the prediction's radius).
  EXPECT_LE(std::abs(targetAt(at("via0")).x - kVia[0].x),
            chaseOptions().prediction.via_point_radius + kTimeTol);
  EXPECT_LE(std::abs(targetAt(at("via1")).x - kVia[1].x),
            chaseOptions().prediction.via_point_radius + kTimeTol);
  // The end of the chase braked the drone to a stop.
  EXPECT_GE(r.drone.stops, 1);
  r.runUntil(r.t + 3.0);
  EXPECT_LT(r.drone.plan().stateAt(r.now()).velocity.norm(), kRestSpeed);
  EXPECT_GT(r.clearance(), 0.0);
}

TEST(ChaseNavigator, FailedReplansReportReplanFailedThenFallback) {
  Rig r;
  ChaseOptions co = chaseOptions();
  co.pipeline.time_budget = 1e-7;  // [s] no replan fits: every one fails
  co.pipeline.enforce_time_budget = true;
  r.nav.setOptions(co, {});
  r.nav.initialize();
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.runUntil(3.0);
  const auto seq = r.events.only(
      {"replan_failed", "fallback:hover", "fallback:brake", "fallback:keep_last_plan"});
  ASSERT_GE(seq.size(), 4u);
  for (std::size_t i = 0; i + 1 < seq.size(); i += 2) {
    EXPECT_EQ(seq[i], "replan_failed");
    EXPECT_EQ(seq[i + 1], "fallback:hover");  // never adopted a plan: it hovers where it started
  }
  EXPECT_EQ(r.nav.state(), State::kChasing);
  EXPECT_LT(r.drone.plan().stateAt(r.now()).velocity.norm(), kRestSpeed);
}

TEST(ChaseNavigator, SuspendAndResumeMidChaseStopSafelyAndContinue) {
  NavigatorOptions no;
  no.finish_delay = 0.0;
  Rig r(no);
  r.nav.initialize();
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.runUntil(9.0);  // via-point 0 reached, drone moving
  ASSERT_EQ(r.nav.viaPointsReached(), 1u);
  const ChaserState before = r.drone.plan().stateAt(r.now());
  ASSERT_GT(before.velocity.norm(), 0.05) << "the drone should be moving mid-chase";
  const int stops = r.drone.stops;
  r.nav.suspend();
  EXPECT_EQ(r.drone.stops, stops + 1);
  // The braking stop starts from the current reference (continuous position and velocity) ...
  const ChaserState b0 = r.drone.plan().stateAt(r.now());
  EXPECT_LT((b0.position - before.position).norm(), kStateTol);
  EXPECT_LT((b0.velocity - before.velocity).norm(), kStateTol);
  EXPECT_EQ(r.drone.plan().kind(), ReferencePlan::Kind::kBrake);
  // ... and stops within v / a, staying clear; no new reference while suspended.
  const double t_stop = before.velocity.norm() / chaseOptions().pipeline.brake_deceleration;
  const int refs = r.drone.references;
  double min_clearance = r.clearance();
  const double t_suspend = r.t;
  r.runUntil(t_suspend + t_stop + 2.0, [&] {
    min_clearance = std::min(min_clearance, r.clearance());
    return false;
  });
  EXPECT_EQ(r.drone.references, refs);
  EXPECT_EQ(r.nav.state(), State::kSuspended);
  EXPECT_LT(r.drone.plan().stateAt(r.now()).velocity.norm(), kRestSpeed);
  EXPECT_GT(min_clearance, chaseOptions().pipeline.plan_min_clearance);
  const Eigen::Vector3d rest = r.drone.plan().stateAt(r.now()).position;
  // Resume: the new reference starts at rest where the drone stopped, the chase goes on.
  r.nav.resume();
  EXPECT_EQ(r.nav.state(), State::kChasing);
  EXPECT_EQ(r.drone.references, refs + 1);
  EXPECT_LT((r.drone.plan().stateAt(r.now()).position - rest).norm(), kStateTol);
  EXPECT_EQ(r.nav.viaPointsReached(), 1u);  // progress kept
  r.runUntil(40.0, [&] { return r.nav.state() != State::kChasing; });
  EXPECT_EQ(r.nav.state(), State::kIdle);
  EXPECT_EQ(r.nav.viaPointsReached(), kVia.size());
  EXPECT_EQ(r.events.only({"via0", "via1"}),
            (std::vector<std::string>{"via0", "via1"}));  // no repeats
  EXPECT_GT(r.drone.references, refs + 1);                // it replanned after resuming
}

TEST(ChaseNavigator, CancelMidChaseStopsAndAllowsANewChase) {
  Rig r;
  r.nav.initialize();
  ASSERT_TRUE(r.nav.startChase(kVia));
  r.runUntil(6.0);
  const ChaserState before = r.drone.plan().stateAt(r.now());
  ASSERT_GT(before.velocity.norm(), 0.05);
  r.nav.cancel();
  EXPECT_EQ(r.nav.state(), State::kIdle);
  EXPECT_EQ(r.events.names.back(), "ended:cancelled");
  EXPECT_LT((r.drone.plan().stateAt(r.now()).velocity - before.velocity).norm(), kStateTol);
  const int refs = r.drone.references;
  r.runUntil(r.t + 2.0);
  EXPECT_EQ(r.drone.references, refs);  // IDLE: no commands
  EXPECT_LT(r.drone.plan().stateAt(r.now()).velocity.norm(), kRestSpeed);
  EXPECT_GT(r.clearance(), chaseOptions().pipeline.plan_min_clearance);
  ASSERT_TRUE(r.nav.startChase({kVia.back()}));
  r.runUntil(r.t + 3.0);
  EXPECT_GT(r.drone.references, refs + 1);
  EXPECT_EQ(r.nav.state(), State::kChasing);
}

TEST(ChaseNavigator, VehicleFaultsEndInErrorWithAnEmergencyStop) {
  struct Fault {
    std::function<void(MockDrone&)> inject;
    ChaseNavigator::ErrorCode code;
  };
  const std::vector<Fault> faults = {
      {[](MockDrone& d) { d.fail_state = true; }, ChaseNavigator::ErrorCode::kVehicleState},
      {[](MockDrone& d) { d.pose_delay = 1.0; }, ChaseNavigator::ErrorCode::kStalePose},
      {[](MockDrone& d) { d.pose_offset = 2.5; }, ChaseNavigator::ErrorCode::kTrackingError},
      {[](MockDrone& d) { d.reject_commands = true; },
       ChaseNavigator::ErrorCode::kCommandRejected}};
  for (const auto& f : faults) {
    Rig r;
    r.nav.initialize();
    ASSERT_TRUE(r.nav.startChase(kVia));
    r.runUntil(1.0);
    f.inject(r.drone);
    r.runUntil(2.5, [&] { return r.nav.state() != State::kChasing; });
    EXPECT_EQ(r.nav.state(), State::kError) << toString(f.code);
    EXPECT_EQ(r.nav.errorReason().code, f.code) << r.nav.errorReason().message;
    EXPECT_FALSE(r.nav.errorReason().message.empty());
    EXPECT_EQ(r.drone.emergencies, 1);
    EXPECT_EQ(r.events.names.back(), "ended:error");
  }
}

TEST(ChaseNavigator, SetpointModeSendsTheReferenceEveryStep) {
  NavigatorOptions no;
  no.command_mode = NavigatorOptions::CommandMode::kSetpoint;
  Rig r(no);
  r.nav.initialize();
  ASSERT_TRUE(r.nav.startChase(kVia));
  const int before = r.drone.setpoints;
  for (int i = 0; i < 40; ++i) {
    r.step();
    const ChaserState ref = r.nav.reference(r.now());
    EXPECT_LT((r.drone.last_setpoint.position - ref.position).norm(), kStateTol);
  }
  EXPECT_EQ(r.drone.setpoints, before + 40);
  EXPECT_EQ(r.drone.references, 0);
}

}  // namespace
}  // namespace cinechaser
