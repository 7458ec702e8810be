#include "batch.hpp"

#include <atomic>
#include <exception>
#include <thread>

namespace redik {

namespace {
std::atomic<int> limit{0};
}  // namespace

void set_threads(int threads) {
    require(threads >= 0, "threads must be >= 0 (0: one per core)");
    limit = threads;
}

int thread_count() {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return limit > 0 ? limit.load() : cores;
}

void share_out(Index count, int threads, const std::function<void(Index, int)>& work) {
    const int team = static_cast<int>(std::min<Index>(count, threads > 0 ? threads : thread_count()));
    std::vector<std::exception_ptr> errors(static_cast<size_t>(count));
    std::atomic<Index> next{0};
    auto worker = [&](int thread) {
        for (Index problem = next++; problem < count; problem = next++) {
            try {
                work(problem, thread);
            } catch (...) {
                errors[static_cast<size_t>(problem)] = std::current_exception();
            }
        }
    };
    // Threads are started for each batch and joined before it returns, so that a forked child starts afresh.
    std::vector<std::thread> pool;
    for (int thread = 1; thread < team; ++thread) pool.emplace_back(worker, thread);
    worker(0);
    for (std::thread& thread : pool) thread.join();
    for (const std::exception_ptr& error : errors)
        if (error) std::rethrow_exception(error);
}

std::vector<Outcome> run_batch(const std::vector<std::shared_ptr<const Definition>>& stacks,
                               const std::vector<Vector>& starts, const RunSettings& settings) {
    const Index count = static_cast<Index>(starts.size());
    require(!stacks.empty() && (stacks.size() == 1 || static_cast<Index>(stacks.size()) == count),
            "one stack for all problems, or one per problem");
    bool compiled = true;
    for (const auto& stack : stacks) compiled = compiled && stack->compiled();
    const int threads = compiled ? thread_count() : 1;
    std::vector<std::unique_ptr<Workspace>> workspaces(static_cast<size_t>(threads));
    std::vector<Outcome> outcomes(static_cast<size_t>(count));
    share_out(count, threads, [&](Index problem, int thread) {
        const auto& stack = stacks.size() == 1 ? stacks[0] : stacks[static_cast<size_t>(problem)];
        auto& workspace = workspaces[static_cast<size_t>(thread)];
        if (!workspace)
            workspace = std::make_unique<Workspace>(stack);
        else
            workspace->use(stack);
        outcomes[static_cast<size_t>(problem)] = run(*workspace, starts[static_cast<size_t>(problem)], settings);
    });
    return outcomes;
}

}  // namespace redik
