#pragma once
// The mappings of the chunked long-sequence forward (selective_scan_chunked.cuh): how its work is
// laid out over lanes, warps and blocks, and which of its state-loop and loading schemes it uses.
#include "models/ops/selective_scan/selective_scan_chunked_util.cuh"

namespace mdqn::ops::cuda::detail {

// One mapping of the chunked forward. TL lanes per channel (log2 TL shuffle rounds per scan), WARPS
// warps per block, CHAN channels per thread, MINB blocks per SM asked of the register allocator,
// ITEMS consecutive steps per lane (4, 8 or 16: one, two or four 16-byte loads per row). ZEARLY: z is loaded
// with u and delta at the chunk's start, so its latency hides behind the state loop (8 or 16 more
// live registers); otherwise after the loop, where the gate needs it.
// TWOPASS: per state, a lane first composes only its total map (the product of its decays as one
// exp2 of the summed dt, the offset by a Horner chain), and after the shuffle scan walks its steps
// again from the state entering it, h = a h + b, y += C h: one multiply per step fewer than keeping
// every prefix map (P_i, Q_i) and forming P_i h_in + Q_i.
// NS: states per iteration of the state loop (1 or 2; ck_state_maps). PF: the next chunk's u and delta
// are loaded right after this chunk's state loop (in the registers its maps used), so their latency
// hides behind the gate and the stores instead of stalling every warp at the next chunk's start.
// ZL1: z (loaded after the state loop) is asked of L1 at the chunk's start (prefetch.global.L1, no
// register held): ncu on an H200 put 11% of mapping 14's stall samples on the gate's first use of z.
template <int TL, int WARPS, int CHAN, int MINB, int ITEMS = 8, bool ZEARLY = true, bool TWOPASS = false, int NS = 1,
          bool PF = false, bool ZL1 = false>
struct CkCfg {
  static constexpr int kTL = TL, kWarps = WARPS, kChan = CHAN, kMinBlocks = MINB, kItems = ITEMS, kStates = NS;
  static constexpr bool kZEarly = ZEARLY, kTwoPass = TWOPASS, kPrefetch = PF, kZL1 = ZL1;
  static_assert(!(ZL1 && ZEARLY), "ZL1 prefetches a z that is loaded late; with ZEARLY it is already in registers");
  // 3-4 blocks per SM need most of the SM's memory as shared: the launcher asks for that carveout.
  static constexpr bool kMaxShared = MINB > 2;
  static constexpr int kThreads = 32 * WARPS;
  static constexpr int kChunk = TL * ITEMS;               // steps per scan
  static constexpr int kRows = WARPS * (32 / TL) * CHAN;  // channels per block
  static_assert(kCkTile % kChunk == 0, "a tile holds whole chunks");
  // 16: a lane's steps stay inside one ck_pad segment of 32, so its 16-byte B/C reads need no split.
  static_assert(ITEMS == 4 || ITEMS == 8 || ITEMS == 16, "a lane's steps are one, two or four float4");
};
// The variants the benchmark compares (MDQN_SCAN_CK_VARIANT selects one; the tests run them all).
// Channels resident per SM (kRows x blocks per SM) set how many waves of blocks a shape takes, and
// each block walks the whole sequence, so a partial last wave idles most of the GPU.
// 0: 8 lanes x 8 steps, 2 channels per thread, 8 warps (64 channels per block, 2 blocks per SM);
// 1: 4 lanes (one fewer shuffle round; at (16, 2048) one wave), 4 warps, 4 blocks per SM;
// 2: one channel per thread (32 per block), fewer registers, 3 blocks per SM;
// 3: as 2 with 4 steps per lane and 4 blocks per SM (32 warps per SM, 128 channels);
// 4: 4 lanes x 8 steps, one channel per thread (64 per block), 4 blocks per SM (one wave at (16, 2048));
// 5: as 4 with 4 steps per lane (fewer registers, 2 shuffle rounds per 4 steps);
// 6: as 2 with z loaded after the state loop (the A/B of ZEARLY);
// 7: 8 lanes x 16 steps (a 128-step scan), z late: the shuffle scan, the per-state shared-memory
//    reads and the loop (about 40 of the ~100 instructions per state at 8 steps, ncu) serve twice
//    the steps, at 2 blocks per SM (64 channels);
// 8: 4 lanes x 16 steps (2 shuffle rounds), z late, 2 blocks per SM (128 channels);
// 9, 10: 8 and 7 with the two-pass state loop (TWOPASS);
// 11-13: two-pass, 8 steps per lane, two states per iteration (NS = 2): 4 lanes at 2 and at 3 blocks
//    per SM, and 2 lanes (one shuffle round) at 4 blocks of 4 warps;
// 14, 15: 9 and 8 with the next chunk's u and delta loaded one chunk ahead (PF);
// 16-19: two channels per thread at 8 steps per lane, two-pass (16, 17: 4 lanes, 4 warps, 4 blocks
//    per SM; 18, 19: 8 lanes, 8 warps, 2 blocks per SM; 17 and 19 with PF). ncu on an H200 put the
//    L1/shared pipe at 78% for 14, its busiest unit: each B/C value read from shared memory serves
//    two channels here, half the shared wavefronts per element, for ~10% more instructions;
// 20, 21: 14 and 17 with z asked of L1 at the chunk's start (ZL1).
// On an H200 (2026-12-24) 16-19 were 10-60% slower than 14 (half the steps per lane: twice the
// shuffle rounds per step) and 20 within 0.3% of it, at six shapes (docs/performance.md).
// 14 is the default (kChunkedFwdVariant): on an H100 (2026-12-22, docs/performance.md) the fastest
// at 4 of 6 shapes and within 1% of the fastest at the other two; 1.297 ms at (16, 2048, 4096, 16)
// against 1.378 for 9 and 1.392 for 8.
using CkCfg0 = CkCfg<8, 8, 2, 2>;
using CkCfg1 = CkCfg<4, 4, 2, 4>;
using CkCfg2 = CkCfg<8, 8, 1, 3>;
using CkCfg3 = CkCfg<8, 8, 1, 4, 4>;
using CkCfg4 = CkCfg<4, 8, 1, 4, 8>;
using CkCfg5 = CkCfg<4, 8, 1, 4, 4>;
using CkCfg6 = CkCfg<8, 8, 1, 3, 8, false>;
using CkCfg7 = CkCfg<8, 8, 1, 2, 16, false>;
using CkCfg8 = CkCfg<4, 8, 1, 2, 16, false>;
using CkCfg9 = CkCfg<4, 8, 1, 2, 16, false, true>;
using CkCfg10 = CkCfg<8, 8, 1, 2, 16, false, true>;
using CkCfg11 = CkCfg<4, 8, 1, 2, 8, false, true, 2>;
using CkCfg12 = CkCfg<2, 4, 1, 4, 8, false, true, 2>;
using CkCfg13 = CkCfg<4, 8, 1, 3, 8, false, true, 2>;
using CkCfg14 = CkCfg<4, 8, 1, 2, 16, false, true, 1, true>;
using CkCfg15 = CkCfg<4, 8, 1, 2, 16, false, false, 1, true>;
using CkCfg16 = CkCfg<4, 4, 2, 4, 8, false, true, 1, false>;
using CkCfg17 = CkCfg<4, 4, 2, 4, 8, false, true, 1, true>;
using CkCfg18 = CkCfg<8, 8, 2, 2, 8, false, true, 1, false>;
using CkCfg19 = CkCfg<8, 8, 2, 2, 8, false, true, 1, true>;
using CkCfg20 = CkCfg<4, 8, 1, 2, 16, false, true, 1, true, true>;
using CkCfg21 = CkCfg<4, 4, 2, 4, 8, false, true, 1, true, true>;

}  // namespace mdqn::ops::cuda::detail
