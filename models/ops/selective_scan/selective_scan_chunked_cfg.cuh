#pragma once
// The layout of the chunked long-sequence forward (selective_scan_chunked.cuh): how its work is laid
// out over lanes, warps and blocks.
#include "models/ops/selective_scan/selective_scan_chunked_util.cuh"

namespace mdqn::ops::cuda::detail {

// A channel is kTL = 4 lanes of a warp (two shuffle rounds per scan), each lane owning kItems = 16
// consecutive steps (four 16-byte loads per row) of a kChunk = 64-step chunk; a block is kWarps = 8
// warps, 64 channels of one (batch, B/C group); 2 blocks per SM are asked of the register allocator.
// Per state a lane first composes only its total map (the product of its decays as one exp2 of the
// summed dt, the offset by a Horner chain) and, after the shuffle scan, walks its steps again from
// the state entering it (selective_scan_chunked_state.cuh). The next chunk's u and delta are loaded
// right after this chunk's state loop, so their latency hides behind the gate and the stores; z
// loads after the loop, where the gate needs it.
// Chosen among 22 measured layouts (lanes, steps per lane, channels per thread, blocks per SM, when z
// and the next u/delta load, one- or two-pass state loop, states per iteration): on an H100 the
// fastest at 4 of 6 long-sequence shapes and within 1% of the fastest at the other two, 1.297 ms at
// (16, 2048, 4096, 16) against 1.378 ms for the next; on an H200 the fastest at 5 of 6 and 1.2%
// behind at the sixth (docs/performance.md).
struct CkCfg {
  static constexpr int kTL = 4, kWarps = 8, kMinBlocks = 2, kItems = 16;
  static constexpr int kThreads = 32 * kWarps;
  static constexpr int kChunk = kTL * kItems;         // steps per scan
  static constexpr int kRows = kWarps * (32 / kTL);  // channels per block
  static_assert(kCkTile % kChunk == 0, "a tile holds whole chunks");
  // 16: a lane's steps stay inside one ck_pad segment of 32, so its 16-byte B/C reads need no split.
  static_assert(kItems % 4 == 0 && kItems <= 16, "a lane's steps are whole float4s within one segment");
};

}  // namespace mdqn::ops::cuda::detail
