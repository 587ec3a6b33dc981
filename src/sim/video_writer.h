// H.264 mp4 writer that pipes raw frames into an ffmpeg process (no libav* link dependency). Frames are given as
// RGB and piped as yuv420p, converted here with OpenCV (SIMD): half the bytes through the pipe, and ffmpeg's own
// rgb24 -> yuv420p conversion (swscale) cost as much CPU as a third of the encoding.
// ffmpeg runs in its own process group: a Ctrl-C on the terminal (SIGINT to the foreground group) reaches sag,
// which ends the run and then closes the pipe, and not ffmpeg, which would end the file on its own and exit 255;
// SIGINT and SIGTERM stay blocked in ffmpeg (common/spawn.h says why), so not even one sent to it ends the file.
// If sag dies, ffmpeg reads the end of its input and finishes the file.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sag::sim {

class VideoWriter {
 public:
  VideoWriter() = default;
  ~VideoWriter();  // closes (waits for ffmpeg) if still open
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Start `ffmpeg -f rawvideo -pix_fmt yuv420p ... -i - -c:v libx264 -preset preset path` (posix_spawnp, its own
  // process group); ffmpeg's messages go to path + ".log".
  // width and height must be even (yuv420p); preset one of kPresets, x264's speed / file size trade-off at the
  // same quality setting (CRF 23): measured on 20 s of 960x540, each step slower costs 1.2-1.5x the encoding CPU
  // and gives a file less than half as large. Returns false with *error set (if given) for a bad argument, or
  // when ffmpeg is not on PATH or cannot be started; the caller can go on without video.
  static constexpr const char* kPresets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast", "medium"};
  static constexpr const char* kDefaultPreset = "superfast";
  bool open(const std::string& path, int width, int height, double fps, std::string* error = nullptr,
            const std::string& preset = kDefaultPreset);

  // Append one frame: width*height*3 bytes, RGB, rows top-down. Wrong sizes and writes after ffmpeg died are
  // dropped and make close() report failure.
  void write(const std::vector<uint8_t>& rgb);

  // Finish the file (close the pipe, wait for ffmpeg); true if every frame was accepted and ffmpeg exited with
  // status 0.
  bool close();

  bool isOpen() const { return fd_ >= 0; }
  long framesWritten() const { return frames_; }
  const std::string& logPath() const { return log_path_; }
  pid_t ffmpegPid() const { return pid_; }  // -1 when not open

 private:
  int fd_ = -1;     // the write end of ffmpeg's stdin
  pid_t pid_ = -1;  // ffmpeg
  int width_ = 0, height_ = 0;
  long frames_ = 0;
  bool failed_ = false;
  std::string log_path_;
  std::vector<uint8_t> yuv_;  // one I420 frame, sized at open
};

}  // namespace sag::sim
