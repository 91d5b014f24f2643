#pragma once
// Reading back the frames demix wrote (particles.pvd, frames/*.vtu and, when
// the run wrote contacts, contacts.pvd and frames/contacts_*.vtp) for
// `demix analyze`. Only demix's own layout is read: inline binary arrays with
// UInt64 headers. A file that is not such a frame is an InputError naming it.
#include <string>
#include <vector>

#include "measure/snapshot.hpp"

namespace demix {

struct FrameFiles {
  double time = 0;
  std::string particles;  // path of the .vtu
  std::string contacts;   // path of the contacts .vtp, empty when the run wrote none
};

// The frames of a run folder in time order.
std::vector<FrameFiles> list_frames(const std::string& run_dir);

// One frame as a Snapshot (contacts included when the frame has them).
Snapshot read_frame(const FrameFiles& f);

}  // namespace demix
