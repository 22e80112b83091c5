#pragma once

namespace cohflow::dem
{
  /// The instruction set the engine was compiled for: "default" (the
  /// compiler's default target) or the value of COHFLOW_DEM_ARCH, whose
  /// fused multiply-adds change trajectories in their last bits.
  const char *
  engine_instruction_set();
} // namespace cohflow::dem
