#include "job.h"

namespace drapery {

JobResult runJobNow(Job& job, JobControl* control) {
    JobControl own;
    JobControl& c = control ? *control : own;
    if (job.work) job.work(c);
    JobResult result = job.finish ? job.finish() : JobResult{};
    if (job.after) job.after(result.command != nullptr);
    return result;
}

}  // namespace drapery
