#pragma once

// A benchmark's trials in worker processes side by side (bench tables --jobs N): each worker
// is this program again on one shard of the experiment (--shard), writing its trial records
// into the same folder as one job would (each trial is seeded and runs alone, so the records
// are the same); the caller renders the tables when every worker is done.

#include <QString>
#include <QStringList>

namespace evlm::cli {

/// The shard of an experiment a command runs: trials k with k mod count = index - 1.
struct Shard {
    int index = 1;
    int count = 1;
};

/// Worker `j` (0-based) of `jobs`, within the caller's own shard: the caller's arguments
/// without --jobs and --shard, with --shard (i + n*j)/(n*jobs) and --worker. Together the
/// workers run every trial of the caller's shard, once.
QStringList workerArguments(const QStringList& options, int j, int jobs, Shard own);

/// Runs `jobs` workers of `command` ("bench tables") with the caller's `options` (its
/// arguments after the command's name), their output forwarded; waits for all of them. The
/// exit code of the first that failed (having said which and why), or 0.
int runWorkers(const QStringList& command, const QStringList& options, int jobs, Shard own);

} // namespace evlm::cli
