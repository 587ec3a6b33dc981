// Helper processes that a stopped run still needs (ffmpeg finishing the video, gnuplot drawing the plots): a
// Ctrl-C or SIGTERM meant for the run (app/interrupt.h) must not reach them.
#pragma once

#include <spawn.h>
#include <sys/types.h>

#include <string>

namespace sag {

// True if an executable `name` is on $PATH (as posix_spawnp would find it). No shell: a `sh -c 'command -v ...'`
// would run in the run's process group, where a Ctrl-C while a stopped run writes its folder kills it (seen under
// load: "gnuplot not found", no plots).
bool onPath(const std::string& name);

// posix_spawnp(file, argv) with the child in a process group of its own from its first instruction (a Ctrl-C on
// the terminal goes to the run's group, not to the helper) and with SIGINT and SIGTERM blocked in it and in what
// it execs. Why blocked: glibc's child starts with every signal blocked and joins its new group only then, so a
// signal sent to the run's group in that instant stays pending in the child and, once the mask is restored,
// would kill the helper. SIGPIPE is reset to its default. file_actions may be null. Returns posix_spawnp's error
// code (0: started, *pid set).
int spawnHelper(pid_t* pid, const char* file, char* const argv[], const posix_spawn_file_actions_t* file_actions);

// waitpid(pid) resumed after EINTR (the run's stop handler may interrupt it). The exit status as std::system
// gives it; -1 if the wait failed.
int waitHelper(pid_t pid);

}  // namespace sag
