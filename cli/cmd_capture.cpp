// wncs capture: record the frames of docs/protocol.md from a serial port (a board's UART, a USB-serial
// adaptor on the link, or a pseudo-terminal) into the logs `wncs sysid fit` and `wncs estimate` read.
// The port: termios raw 8N1 at the system file's [codegen] baud, read with poll() and a timeout; Ctrl-C
// (SIGINT), --duration or the port closing ends the capture, and the files are then written whole.
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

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
#include "wncs/core/system.hpp"

namespace wncs::cli {

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_sigint(int) { g_stop = 1; }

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
    "seconds, on Ctrl-C, or when the port closes; the files are then written whole (atomically).\n\n"
    "--out RUN.csv: the identification run for `wncs sysid fit` (columns t,u,y: t = the plant's sample\n"
    "instants seq x T [s], u = the drive each speed frame acknowledges [PWM counts], y = speed [rps] =\n"
    "the wire value / [codegen] speed_scale). --events LOG.csv: the controller event log for\n"
    "`wncs estimate` (t_ms,event,seq: t_ms = host time [ms], drive frame = send, speed frame = recv, and a\n"
    "tick every T, which the link does not carry). A plant node generated with [codegen] ident streams\n"
    "its own identification run (docs/protocol.md): --out is then that run (t = sample x T, u = the drive\n"
    "it applied, y = the speed it measured), and the capture ends by itself when the run is complete.\n"
    "On a terminal, progress (bytes, frames, bad frames)\n"
    "is shown on stderr; --quiet silences it. The summary (table or json) goes to stdout.\n"
    "Exit codes: 0 ok, 1 the port cannot be used or no frame arrived (nothing written), 2 usage.";

constexpr std::string_view kExamples =
    "  wncs capture --port /dev/ttyACM0 --duration 30 --out run.csv && wncs sysid fit run.csv\n"
    "  wncs capture --port /dev/ttyUSB0 --events log.csv && wncs estimate log.csv   # Ctrl-C to stop\n"
    "  wncs capture --port /dev/ttyACM0 --baud 9600 --config motor.toml --out run.csv\n"
    "  wncs capture --port /dev/ttyACM0 --config ident.toml --out run.csv   # a plant node with [codegen] ident";

}  // namespace

int cmd_capture(const Args& args) {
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

  Port port(port_path, baud);
  g_stop = 0;
  struct sigaction sa {
  }, old_int{}, old_term{};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  Progress progress(vm.count("quiet") > 0, std::chrono::milliseconds(0));
  std::vector<capture::Frame> frames;
  std::uint8_t buf[4096];
  std::string ended = "port closed";
  for (;;) {
    if (g_stop) {
      ended = "interrupted";
      break;
    }
    const double elapsed = std::chrono::duration<double>(clock::now() - t_start).count();
    if (duration > 0 && elapsed >= duration) {
      ended = "duration reached";
      break;
    }
    pollfd p{port.fd(), POLLIN, 0};
    const int r = ::poll(&p, 1, 100);  // the read timeout: 0.1 s, so Ctrl-C and --duration act at once
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw InputError(fmt::format("reading {}: {}", port_path, std::strerror(errno)));
    if (r > 0) {
      const ssize_t n = ::read(port.fd(), buf, sizeof buf);
      if (n > 0) {
        const double t = std::chrono::duration<double>(clock::now() - t_start).count();
        frames.clear();
        dec.feed(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)), frames);
        for (const auto& f : frames) rec.add(t, f);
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
      progress.update(fmt::format("capture {}: {:.1f} s, {} bytes, {} frames, {} bad", port_path, elapsed, s.bytes,
                                  s.frames, s.bad_crc));
    }
  }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  progress.done();
  const auto& s = dec.stats();
  const auto& ls = rec.stats();
  if (s.frames == 0)
    throw InputError(fmt::format("no frame received on {} ({}, {} bytes, {} bad frames): is the baud ({}) right?",
                                 port_path, ended, s.bytes, s.bad_crc, baud));
  if (vm.count("out")) {
    if (rec.run_rows() == 0)
      throw InputError(fmt::format("{}: no speed frame in the capture ({} frames): nothing to write to {}", port_path,
                                   s.frames, vm["out"].as<std::string>()));
    write_file_atomic(vm["out"].as<std::string>(), rec.run_csv());
  }
  if (vm.count("events")) write_file_atomic(vm["events"].as<std::string>(), rec.events_csv());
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
    if (vm.count("out"))
      std::cout << fmt::format("wrote {} ({} rows t,u,y)\n", vm["out"].as<std::string>(), rec.run_rows());
    if (vm.count("events")) std::cout << fmt::format("wrote {}\n", vm["events"].as<std::string>());
  }
  return 0;
}

}  // namespace wncs::cli
