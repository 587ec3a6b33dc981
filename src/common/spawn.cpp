#include "common/spawn.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

extern char** environ;

namespace sag {

bool onPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path || name.empty()) return false;
  std::string candidate;
  for (const char* p = path;; ++p) {
    const char* end = std::strchr(p, ':');
    const size_t len = end ? static_cast<size_t>(end - p) : std::strlen(p);
    candidate.assign(p, len);  // an empty entry means the current directory
    candidate += len ? "/" + name : "./" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return true;
    if (!end) return false;
    p = end;
  }
}

int spawnHelper(pid_t* pid, const char* file, char* const argv[], const posix_spawn_file_actions_t* file_actions) {
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t blocked, defaults;
  sigemptyset(&blocked);
  sigaddset(&blocked, SIGINT);
  sigaddset(&blocked, SIGTERM);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);  // the writer's thread may have it blocked or ignored; the helper gets the default
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setsigmask(&attr, &blocked);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  const int rc = posix_spawnp(pid, file, file_actions, &attr, argv, environ);
  posix_spawnattr_destroy(&attr);
  return rc;
}

int waitHelper(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

}  // namespace sag
