// Many problems at once, shared out over threads without the GIL.
//
// The documented home is redik/solvers/batch.py. Each problem runs the very code of a single run, in a
// workspace of its thread, so a batch gives bit for bit what the problems give one by one.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "runs.hpp"

namespace redik {

// At most this many threads (0: one per core); a batch with a task or limit written in Python runs on one.
void set_threads(int threads);
int thread_count();

// Calls work(problem, thread) for every problem in [0, count) over `threads` threads (0: thread_count()),
// each thread asking for the next problem as it finishes one. Rethrows the error of the lowest problem.
void share_out(Index count, int threads, const std::function<void(Index, int)>& work);

// run() of each problem: its stack (one per problem, or one for all) from its start.
std::vector<Outcome> run_batch(const std::vector<std::shared_ptr<const Definition>>& stacks,
                               const std::vector<Vector>& starts, const RunSettings& settings);

}  // namespace redik
