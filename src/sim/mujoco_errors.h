// MujocoErrorsThrow: while it lives, a MuJoCo error (mju_user_error, which would exit the process) throws
// std::runtime_error("MuJoCo: ...") instead, so that a failing mjv_makeScene or mjr_makeContext is an error the
// caller reports. Internal to src/sim/.
#pragma once

#include <mujoco/mujoco.h>

#include <stdexcept>
#include <string>

namespace sag::sim {

inline void throwMujocoError(const char* msg) { throw std::runtime_error(std::string("MuJoCo: ") + msg); }

struct MujocoErrorsThrow {
  void (*saved)(const char*);
  MujocoErrorsThrow() : saved(mju_user_error) { mju_user_error = throwMujocoError; }
  ~MujocoErrorsThrow() { mju_user_error = saved; }
};

}  // namespace sag::sim
