// wncs capture: record the frames of docs/protocol.md from a serial port (a board's UART, a USB-serial
// adaptor on the link, or a pseudo-terminal) into the logs `wncs sysid fit` and `wncs estimate` read.
// The port: termios raw 8N1 at the system file's [codegen] baud, read with poll() and a timeout; Ctrl-C
// (SIGINT), SIGTERM, SIGHUP, --duration or the port closing ends the capture. The files are written as the
// frames arrive (whole CSV rows, one write per read of the port, fsync every second), so a capture killed in
// any way leaves the rows so far; a file that already exists is replaced only when the capture ends (the new
// one is written beside it, then renamed over it).
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>
#include <memory>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "progress.hpp"
#include "wncs/capture/frames.hpp"
#include "wncs/capture/log.hpp"
#include "wncs/codegen/codegen.hpp"
#include "wncs/core/append_file.hpp"
#include "wncs/core/system.hpp"

namespace wncs::cli {

namespace cmd_capture_impl {  // this file's own names: the CLI's sources are compiled in batches (WNCS_UNITY)
namespace {

volatile std::sig_atomic_t g_stop = 0;  ///< the signal that ends the capture (0: none yet)
extern "C" void on_stop_signal(int sig) { g_stop = sig; }

const char* ended_by(int sig) {
  switch (sig) {
    case SIGINT: return "interrupted";
    case SIGTERM: return "terminated";
    case SIGHUP: return "hung up";
    default: return "stopped";
  }
}

/// The files of a capture, written as the recorder produces their text.
struct Outputs {
  std::unique_ptr<AppendFile> run, events;
  /// Write what the recorder has completed since the last call (whole rows); the t_m samples are not kept.
  void drain(capture::Recorder& rec) {
    put(run.get(), rec.take_run());
    put(events.get(), rec.take_events());
    (void)rec.take_firmware_tm();
  }
  void sync() {
    if (run) run->sync();
    if (events) events->sync();
  }

 private:
  static void put(AppendFile* f, const capture::Chunk& c) {
    if (!f) return;
    if (c.restart) f->restart();
    if (!c.text.empty()) f->append(c.text);
  }
};

speed_t baud_constant(long baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    default: throw UsageError(fmt::format("--baud must be 9600, 19200, 38400, 57600 or 115200, got {}", baud));
  }
}

/// The port, opened raw 8N1 at `baud`; closed by the destructor (the settings are restored).
class Port {
 public:
  Port(const std::string& path, long baud) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw InputError(fmt::format("cannot open serial port {}: {}", path, std::strerror(errno)));
    if (::tcgetattr(fd_, &saved_) != 0) {
      const int e = errno;
      ::close(fd_);
      throw InputError(fmt::format("{} is not a serial port (tcgetattr: {})", path, std::strerror(e)));
    }
    termios t = saved_;
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    const speed_t sp = baud_constant(baud);
    if (::cfsetispeed(&t, sp) != 0 || ::cfsetospeed(&t, sp) != 0 || ::tcsetattr(fd_, TCSANOW, &t) != 0) {
      const int e = errno;
      ::close(fd_);
      throw InputError(fmt::format("cannot set {} to {} baud raw 8N1: {}", path, baud, std::strerror(e)));
    }
    // No flush: bytes already queued are decoded too (a partial first frame is skipped by the decoder).
  }
  ~Port() {
    ::tcsetattr(fd_, TCSANOW, &saved_);
    ::close(fd_);
  }
  Port(const Port&) = delete;
  Port& operator=(const Port&) = delete;
  int fd() const { return fd_; }

 private:
  std::string path_;
  int fd_ = -1;
  termios saved_{};
};

constexpr std::string_view kDescription =
    "Record the frames of docs/protocol.md from a serial port: a board's UART (/dev/ttyACM0,\n"
    "/dev/ttyUSB0), a USB-serial adaptor listening on the link, or a pseudo-terminal. The port is set\n"
    "raw 8N1 at the baud of the system file's [codegen] baud (default 115200) unless --baud; frames are\n"
    "checked (CRC-8) and a bad one is counted, never written. The capture ends after --duration\n"
    "seconds, on Ctrl-C (SIGINT), SIGTERM or SIGHUP (the terminal closed), or when the port closes.\n"
    "The files are written as the frames arrive: whole CSV rows after every read of the port, synced to\n"
    "disk every second, so a capture killed in any way (SIGKILL, a crash, the machine off) leaves the\n"
    "header and the rows so far, which sysid fit and estimate read; a clean end adds a last comment\n"
    "line with the row count. A file that exists already is kept until the capture ends: the new one\n"
    "is written beside it (FILE.partial-XXXXXX, named on stderr) and renamed over it at the end.\n\n"
    "--out RUN.csv: the identification run for `wncs sysid fit` (columns t,u,y: t = the plant's sample\n"
    "instants seq x T [s], u = the drive each speed frame acknowledges [PWM counts], y = speed [rps] =\n"
    "the wire value / [codegen] speed_scale). --events LOG.csv: the controller event log for\n"
    "`wncs estimate` (t_ms,event,seq: t_ms = host time [ms], drive frame = send, speed frame = recv, and a\n"
    "tick every T, which the link does not carry). A plant node generated with [codegen] ident streams\n"
    "its own identification run (docs/protocol.md): --out is then that run (t = sample x T, u = the drive\n"
    "it applied, y = the speed it measured), and the capture ends by itself when the run is complete.\n"
    "On a terminal, progress (bytes, frames, bad frames)\n"
    "is shown on stderr; --quiet silences it. The summary (table or json) goes to stdout.\n"
    "Exit codes: 0 ok, 1 the port cannot be used or no frame arrived (nothing written) or a file\n"
    "could not be written (the rows before the error are kept), 2 usage.";

constexpr std::string_view kExamples =
    "  wncs capture --port /dev/ttyACM0 --duration 30 --out run.csv && wncs sysid fit run.csv\n"
    "  wncs capture --port /dev/ttyUSB0 --events log.csv && wncs estimate log.csv   # Ctrl-C to stop\n"
    "  wncs capture --port /dev/ttyACM0 --baud 9600 --config motor.toml --out run.csv\n"
    "  wncs capture --port /dev/ttyACM0 --config ident.toml --out run.csv   # a plant node with [codegen] ident";

}  // namespace
}  // namespace cmd_capture_impl

int cmd_capture(const Args& args) {
  using namespace cmd_capture_impl;
  po::options_description desc("Options");
  desc.add_options()("port", po::value<std::string>()->value_name("DEV"), "serial port to read (required)")(
      "baud", po::value<long>()->value_name("B"), "baud rate (default: [codegen] baud of the system, 115200)")(
      "duration", po::value<std::string>()->value_name("S"),
      "stop after S seconds (default: until Ctrl-C or the port closes)")(
      "out", po::value<std::string>()->value_name("RUN.csv"), "write the identification run (t,u,y) for sysid fit")(
      "events", po::value<std::string>()->value_name("LOG.csv"), "write the event log (t_ms,event,seq) for estimate")(
      "quiet,q", "no progress on stderr");
  auto parsed = parse(args, desc, "--port DEV [--baud B] [--duration S] [--out RUN.csv] [--events LOG.csv]",
                      kDescription, kExamples);
  if (!parsed) return 0;
  const auto& vm = parsed->vm;
  if (!vm.count("port")) throw UsageError("missing --port DEV (see --help)");
  if (!vm.count("out") && !vm.count("events"))
    throw UsageError("nothing to write: give --out RUN.csv and/or --events LOG.csv");
  if (parsed->format == Format::csv)
    throw UsageError("--format csv: the CSV files are --out and --events; use table or json");
  double duration = -1;
  if (vm.count("duration")) {
    duration = parse_duration(vm["duration"].as<std::string>(), "--duration");
    if (!(duration > 0)) throw UsageError(fmt::format("--duration must be > 0 s, got {}", duration));
  }
  const Config cfg = load_config(*parsed);
  const System sys = system_from_config(cfg);
  const codegen::FirmwareOptions fo = codegen::options_from_config(cfg);
  const long baud = vm.count("baud") ? vm["baud"].as<long>() : fo.baud;
  (void)baud_constant(baud);  // a bad --baud is a usage error before the port is touched
  capture::Recorder rec({sys.T, fo.speed_scale});
  capture::Decoder dec;
  const std::string port_path = vm["port"].as<std::string>();

  const std::string out_path = vm.count("out") ? vm["out"].as<std::string>() : "";
  const std::string events_path = vm.count("events") ? vm["events"].as<std::string>() : "";
  if (!out_path.empty() && out_path == events_path)
    throw UsageError(fmt::format("--out and --events are the same file '{}'", out_path));
  if (out_path == "-" || events_path == "-")
    throw UsageError("--out/--events -: the capture is written to a file as it arrives; give a file name");

  Port port(port_path, baud);
  // The files are created now (a bad path fails before the capture) and written as the frames arrive.
  Outputs files;
  if (!out_path.empty()) files.run = std::make_unique<AppendFile>(out_path, "--out");
  if (!events_path.empty()) files.events = std::make_unique<AppendFile>(events_path, "--events");
  for (const AppendFile* f : {files.run.get(), files.events.get()})
    if (f && f->beside())
      std::cerr << fmt::format("{} exists: the capture is written to {} and renamed over it when it ends\n", f->path(),
                               f->partial_path());
  g_stop = 0;
  struct sigaction sa {
  }, old_int{}, old_term{}, old_hup{}, old_pipe{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  ::sigaction(SIGHUP, &sa, &old_hup);  // the terminal or SSH session closed: end cleanly, as Ctrl-C
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  ::sigaction(SIGPIPE, &ign, &old_pipe);  // a closed stderr pipe must not kill the capture
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  auto last_sync = t_start;
  Progress progress(vm.count("quiet") > 0, std::chrono::milliseconds(0));
  std::vector<capture::Frame> frames;
  std::uint8_t buf[4096];
  std::string ended = "port closed";
  std::string error;  // what ended the capture early (the rows before it are kept)
  try {
    for (;;) {
      if (g_stop) {
        ended = ended_by(g_stop);
        break;
      }
      const auto now = clock::now();
      const double elapsed = std::chrono::duration<double>(now - t_start).count();
      if (duration > 0 && elapsed >= duration) {
        ended = "duration reached";
        break;
      }
      if (now - last_sync >= std::chrono::seconds(1)) {  // the rows written reach the disk at least every second
        files.sync();
        last_sync = now;
      }
      pollfd p{port.fd(), POLLIN, 0};
      const int r = ::poll(&p, 1, 100);  // the read timeout: 0.1 s, so signals and --duration act at once
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) {
        ended = fmt::format("read error: {}", std::strerror(errno));
        break;
      }
      if (r > 0) {
        const ssize_t n = ::read(port.fd(), buf, sizeof buf);
        if (n > 0) {
          const double t = std::chrono::duration<double>(clock::now() - t_start).count();
          frames.clear();
          dec.feed(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)), frames);
          for (const auto& f : frames) rec.add(t, f);
          files.drain(rec);            // every row completed by this read: at least one write per period
          if (rec.ident_complete()) {  // the plant's identification run announced its length: all of it is here
            ended = "identification run complete";
            break;
          }
        } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
          break;  // the other end closed (EOF, or EIO on a pseudo-terminal whose master closed)
        } else if (p.revents & (POLLHUP | POLLERR)) {
          break;
        }
      }
      if (progress.enabled()) {
        const auto& s = dec.stats();
        progress.update(fmt::format("capture {}: {:.1f} s, {} bytes, {} frames, {} bad, {} rows", port_path, elapsed,
                                    s.bytes, s.frames, s.bad_crc, rec.run_rows()));
      }
    }
  } catch (const InputError& e) {
    error = e.what();
  }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  ::sigaction(SIGHUP, &old_hup, nullptr);
  progress.done();
  const auto& s = dec.stats();
  const auto& ls = rec.stats();
  // Keep a file that holds rows; remove one that holds nothing (nothing written, as before the capture).
  auto finish = [&](std::unique_ptr<AppendFile>& f, const std::string& trailer) {
    if (!f) return;
    if (f->bytes() == 0) {
      f->discard();
      return;
    }
    if (error.empty() && !trailer.empty()) f->append(trailer);
    f->commit();
  };
  if (!error.empty()) {
    try {
      finish(files.run, "");
      finish(files.events, "");
    } catch (const InputError& e) {
      error += fmt::format("; {}", e.what());
    }
    ::sigaction(SIGPIPE, &old_pipe, nullptr);
    throw InputError(fmt::format("{} (capture of {} ended after {} frames; the rows written before are kept)", error,
                                 port_path, s.frames));
  }
  if (s.frames == 0) {
    ::sigaction(SIGPIPE, &old_pipe, nullptr);
    throw InputError(fmt::format("no frame received on {} ({}, {} bytes, {} bad frames): is the baud ({}) right?",
                                 port_path, ended, s.bytes, s.bad_crc, baud));
  }
  if (files.run && rec.run_rows() == 0) {
    ::sigaction(SIGPIPE, &old_pipe, nullptr);
    throw InputError(fmt::format("{}: no speed frame in the capture ({} frames): nothing to write to {}", port_path,
                                 s.frames, out_path));
  }
  finish(files.run, rec.run_trailer());
  finish(files.events, rec.events_trailer());
  ::sigaction(SIGPIPE, &old_pipe, nullptr);
  if (parsed->format == Format::json) {
    nlohmann::json j{{"port", port_path},
                     {"baud", baud},
                     {"ended", ended},
                     {"bytes", s.bytes},
                     {"frames", s.frames},
                     {"bad_frames", s.bad_crc},
                     {"unknown_frames", s.unknown},
                     {"skipped_bytes", s.skipped},
                     {"speed_frames", ls.speed},
                     {"drive_frames", ls.drive},
                     {"duplicates", ls.duplicates},
                     {"unmatched", ls.unmatched},
                     {"run_rows", rec.run_rows()},
                     {"event_rows", ls.event_rows},
                     {"ident_frames", ls.ident},
                     {"ident_missing", ls.ident_gaps},
                     {"ident", rec.ident_kind()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format(
        "captured {} at {} baud ({}): {} bytes, {} frames ({} drive, {} speed or log), {} bad frames, "
        "{} skipped bytes, {} duplicates\n",
        port_path, baud, ended, s.bytes, s.frames, ls.drive, s.frames - ls.drive - ls.ident_frames, s.bad_crc,
        s.skipped, ls.duplicates);
    if (rec.has_ident_run())
      std::cout << fmt::format("identification run ({}) streamed by the plant: {} samples, {} missing\n",
                               rec.ident_kind().empty() ? "no 'H' frame seen" : rec.ident_kind(), ls.ident,
                               ls.ident_gaps);
    if (files.run) std::cout << fmt::format("wrote {} ({} rows t,u,y)\n", out_path, rec.run_rows());
    if (files.events) std::cout << fmt::format("wrote {} ({} events t_ms,event,seq)\n", events_path, ls.event_rows);
  }
  return 0;
}

}  // namespace wncs::cli
