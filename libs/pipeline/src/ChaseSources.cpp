#include <cinechaser/pipeline/ChaseSources.h>

namespace cinechaser {

void ObservationQueue::pollObservations(Timestamp /*now*/, TimedPoints& out) {
  out.insert(out.end(), queue_.begin(), queue_.end());
  queue_.clear();
}

}  // namespace cinechaser
