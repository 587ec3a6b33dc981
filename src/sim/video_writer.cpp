#include "sim/video_writer.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/spawn.h"

namespace sag::sim {

VideoWriter::~VideoWriter() {
  if (fd_ >= 0) close();
}

bool VideoWriter::open(const std::string& path, int width, int height, double fps, std::string* error,
                       const std::string& preset) {
  auto fail = [&](const std::string& msg) {
    if (error) *error = "VideoWriter: " + msg;
    return false;
  };
  if (fd_ >= 0) return fail("already open");
  if (width <= 0 || height <= 0 || (width % 2) || (height % 2))
    return fail("size " + std::to_string(width) + "x" + std::to_string(height) +
                " must be positive and even (yuv420p)");
  if (!(fps > 0.0)) return fail("fps must be positive");
  bool known = false;
  std::string presets;
  for (const char* p : kPresets) {
    known = known || preset == p;
    presets += std::string(presets.empty() ? "" : ", ") + p;
  }
  if (!known) return fail("x264 preset '" + preset + "' is not one of " + presets);
  if (!onPath("ffmpeg")) return fail("ffmpeg not found on PATH; no video will be written (apt-get install ffmpeg)");

  log_path_ = path + ".log";
  char fps_s[32];
  std::snprintf(fps_s, sizeof(fps_s), "%.6g", fps);
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  std::vector<std::string> args = {"ffmpeg", "-hide_banner", "-loglevel", "warning", "-f", "rawvideo",
                                   "-pix_fmt", "yuv420p", "-s", size, "-r", fps_s, "-i", "-", "-c:v", "libx264",
                                   "-preset", preset, "-y", path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return fail("pipe failed: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], STDIN_FILENO);  // dup2 clears FD_CLOEXEC on the copy
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = spawnHelper(&pid, "ffmpeg", argv.data(), &fa);  // its own group (see the header)
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    return fail("cannot start ffmpeg: " + std::string(std::strerror(rc)));
  }
  fd_ = fds[1];
  pid_ = pid;
  width_ = width;
  height_ = height;
  frames_ = 0;
  failed_ = false;
  yuv_.resize(3 * static_cast<size_t>(width) * height / 2);
  return true;
}

void VideoWriter::write(const std::vector<uint8_t>& rgb) {
  if (fd_ < 0 || failed_) return;
  const size_t n = 3 * static_cast<size_t>(width_) * height_;
  if (rgb.size() != n) {
    failed_ = true;
    return;
  }
  // I420: the Y plane, then U and V at half resolution (BT.601, limited range, as ffmpeg's own conversion).
  const cv::Mat src(height_, width_, CV_8UC3, const_cast<uint8_t*>(rgb.data()));
  cv::Mat dst(height_ * 3 / 2, width_, CV_8UC1, yuv_.data());
  cv::cvtColor(src, dst, cv::COLOR_RGB2YUV_I420);
  // If ffmpeg died, write() raises SIGPIPE, which would kill the simulation: block it on this thread and
  // swallow a pending one, so a broken pipe is just EPIPE here.
  sigset_t pipe_set, old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  const int fd = fd_;
  const uint8_t* p = yuv_.data();
  size_t left = yuv_.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      failed_ = true;
      if (errno == EPIPE) {
        const timespec zero{0, 0};
        sigtimedwait(&pipe_set, nullptr, &zero);
      }
      break;
    }
    p += w;
    left -= static_cast<size_t>(w);
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  if (!failed_) ++frames_;
}

bool VideoWriter::close() {
  if (fd_ < 0) return false;
  ::close(fd_);  // ffmpeg reads the end of its input and finishes the file
  fd_ = -1;
  const int status = waitHelper(pid_);
  pid_ = -1;
  const bool exited_ok = status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return exited_ok && !failed_;
}

}  // namespace sag::sim
