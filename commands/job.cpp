#include "job.h"

namespace drapery {

JobResult runJobNow(Job& job, JobControl* control) {
    JobControl own;
    JobControl& c = control ? *control : own;
    if (job.work) job.work(c);
    return job.finish ? job.finish() : JobResult{};
}

}  // namespace drapery
