#pragma once
/// @file plant_run.hpp
/// A test harness of lib/firmware (as hil.hpp): the generated UNO *plant* node firmware running in libsimavr
/// against a simulated DC motor, with its UART bytes handed out while it runs (a test bridges them to a
/// pseudo-terminal, live, for `wncs capture`).
///
/// Motor model: the [plant] of the system file, u = the PWM duty the firmware writes (OCR2A, 0..255), stepped
/// exactly (ZOH) every 25 us of simulated time (400 cycles at 16 MHz); its speed y [rps] turns an encoder of
/// `encoder_lines` slots: the shaft angle (trapezoidal integral of y) times the lines counts pulses, and each
/// new pulse is a rising edge on INT0 (PD2, the HC-020K input of wncs_board_uno.c), low again 25 us later.
/// The firmware only sees edges, as on the bench: its speed is pulses / (lines T), the mean speed over the
/// period, quantised to 1 / (lines T) (2.5 rps at 20 lines and T = 20 ms).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wncs/core/system.hpp"

namespace wncs::firmware::hil {

struct PlantRunOptions {
  double duration = 12.0;  ///< s of simulated time, (0, 600]
  int encoder_lines = 20;  ///< as [codegen] encoder_lines, [1, 1000]
  /// 0: as fast as simavr runs; r > 0: simulated time advances at most r times as fast as the wall clock
  /// (1 = a board's own pace, so a reader on the other side sees the bytes as a board would send them).
  double realtime = 0.0;
  /// Called after every simulated ms with the bytes the firmware transmitted in it (may be empty).
  std::function<void(const std::uint8_t* bytes, std::size_t n)> on_uart;
};

struct PlantRunResult {
  std::vector<std::uint8_t> uart_out;  ///< every byte transmitted, in order
  std::vector<double> duty;            ///< OCR2A at the end of each simulated ms (ground truth)
  std::vector<double> speed;           ///< the motor's speed at the end of each ms [rps] (ground truth)
  std::uint64_t pulses = 0;            ///< encoder edges given to the firmware
  std::string firmware_error;          ///< empty, or why the run stopped early
};

/// Run the plant firmware `elf` (ATmega328P at 16 MHz) with the motor of sys.plant. Throws InputError if
/// the options are out of range, the firmware cannot be loaded or this build has no libsimavr.
PlantRunResult run_avr_plant(const std::string& elf, const System& sys, const PlantRunOptions& opt);

}  // namespace wncs::firmware::hil
