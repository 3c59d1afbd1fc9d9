// Writes the binary seeds of fuzz/corpus (run once; the outputs are committed):
//   g++ -std=c++17 make_seeds.cpp -o make_seeds $(for m in io obs serialization poses system core
//   math config
//     containers typemeta rtti img tfest random opengl viz; do echo -n "
//     -I/usr/include/mrpt/$m/include"; done)
//     $(pkg-config --cflags eigen3) -lmrpt-obs -lmrpt-io -lmrpt-serialization -lmrpt-poses
//     -lmrpt-system -lmrpt-rtti -lmrpt-core -lmrpt-math -loctomap -loctomath && ./make_seeds
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/obs/CObservationComment.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/serialization/CArchive.h>
#include <octomap/OcTree.h>
#include <fstream>
int main() {
  using namespace mrpt::obs;
  auto write = [](auto& out) {
    auto ar = mrpt::serialization::archiveFrom(out);
    for (int i = 0; i < 3; ++i) {
      auto o = CObservationRobotPose::Create();
      o->sensorLabel = "target";
      o->timestamp = mrpt::Clock::fromDouble(1000.0 + 0.1 * i);
      o->pose.mean = mrpt::poses::CPose3D(0.1 * i, 0, 0.3, 0, 0, 0);
      ar << *o;
    }
    auto c = CObservationComment::Create();
    c->text = "seed";
    ar << *c;
  };
  {
    mrpt::io::CFileOutputStream f("poses.rawlog");
    write(f);
  }
  {
    mrpt::io::CFileGZOutputStream f("poses.rawlog.gz");
    write(f);
  }
  octomap::OcTree t(0.2);
  for (double x = -0.4; x <= 0.4; x += 0.2)
    for (double y = -0.4; y <= 0.4; y += 0.2) t.updateNode(octomap::point3d(x, y, 0.1), true);
  t.updateNode(octomap::point3d(1, 1, 1), false);
  t.writeBinary("small.bt");
}
