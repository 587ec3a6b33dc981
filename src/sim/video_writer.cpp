#include "sim/video_writer.h"

#include <pthread.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace sag::sim {

namespace {

// Single-quote for /bin/sh: ' -> '\''.
std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

bool ffmpegOnPath() {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::string candidate;
  for (const char* p = path;; ++p) {
    const char* end = std::strchr(p, ':');
    const size_t len = end ? static_cast<size_t>(end - p) : std::strlen(p);
    candidate.assign(p, len);  // an empty entry means the current directory
    candidate += len ? "/ffmpeg" : "./ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return true;
    if (!end) return false;
    p = end;
  }
}

}  // namespace

VideoWriter::~VideoWriter() {
  if (pipe_) close();
}

bool VideoWriter::open(const std::string& path, int width, int height, double fps, std::string* error) {
  auto fail = [&](const std::string& msg) {
    if (error) *error = "VideoWriter: " + msg;
    return false;
  };
  if (pipe_) return fail("already open");
  if (width <= 0 || height <= 0 || (width % 2) || (height % 2))
    return fail("size " + std::to_string(width) + "x" + std::to_string(height) +
                " must be positive and even (yuv420p)");
  if (!(fps > 0.0)) return fail("fps must be positive");
  if (!ffmpegOnPath()) return fail("ffmpeg not found on PATH; no video will be written (apt-get install ffmpeg)");

  log_path_ = path + ".log";
  char fps_s[32];
  std::snprintf(fps_s, sizeof(fps_s), "%.6g", fps);
  const std::string cmd = "ffmpeg -hide_banner -loglevel warning -f rawvideo -pix_fmt rgb24 -s " +
                          std::to_string(width) + "x" + std::to_string(height) + " -r " + fps_s +
                          " -i - -c:v libx264 -pix_fmt yuv420p -preset veryfast -y " + shellQuote(path) +
                          " >/dev/null 2>" + shellQuote(log_path_);
  pipe_ = ::popen(cmd.c_str(), "w");
  if (!pipe_) return fail("popen(ffmpeg) failed: " + std::string(std::strerror(errno)));
  width_ = width;
  height_ = height;
  frames_ = 0;
  failed_ = false;
  return true;
}

void VideoWriter::write(const std::vector<uint8_t>& rgb) {
  if (!pipe_ || failed_) return;
  const size_t n = 3 * static_cast<size_t>(width_) * height_;
  if (rgb.size() != n) {
    failed_ = true;
    return;
  }
  // If ffmpeg died, write() raises SIGPIPE, which would kill the simulation: block it on this thread and
  // swallow a pending one, so a broken pipe is just EPIPE here.
  sigset_t pipe_set, old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  // Frames are ~1 MB: bypass stdio buffering and write the descriptor directly.
  const int fd = fileno(pipe_);
  const uint8_t* p = rgb.data();
  size_t left = n;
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
  if (!pipe_) return false;
  const int status = ::pclose(pipe_);  // closes stdin of ffmpeg, which then finishes the file
  pipe_ = nullptr;
  const bool exited_ok = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return exited_ok && !failed_;
}

}  // namespace sag::sim
