// The fast decoder of the codec (pif/codec.h DecodeShMaps). The colour matrix M^T and the
// coefficient matrix D act on each pixel's vector of maps and the DCT on each map's pixels, so they
// commute: both are applied, as one (M^T kron D) matrix scaled by the steps, to the few nonzero
// quantised values of a block, and the block's maps are then inverse-transformed together (the
// rows of the separable DCT skip all-zero rows and columns), vectorised across maps.
#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "pif/codec.h"
#include "pif/dct.h"
#include "pif/util/parallel_for.h"

namespace pif {
namespace {

constexpr int kLanes = 8;        // maps are padded to a multiple of this (whole SIMD vectors)
constexpr int kJobBlocks = 16;   // blocks of one block row per parallel job
constexpr int kGroupValues = 8;  // quantised values tested for zero at once

// The decode matrix of every map: column p (coded map, stride `pp`) holds, for each output map,
// steps[p] * M(c, r) * D(k, j) with p = c K + j and output r K + k; rows [lo[p], hi[p]) hold its
// nonzeros (rounded out to whole lanes).
struct DecodeMatrix {
  int maps = 0, pp = 0;
  std::vector<float> m;
  std::vector<int> lo, hi;
};

DecodeMatrix MakeDecodeMatrix(const QuantisedMaps& q) {
  const int n = q.channels, k = ShCount(q.lmax);
  if (!q.coeff_matrix.empty() && q.coeff_matrix.size() != static_cast<size_t>(k) * k)
    throw std::invalid_argument("DecodeShMaps: coefficient matrix is not K x K");
  if (!q.colour_matrix.empty() && q.colour_matrix.size() != static_cast<size_t>(n) * n)
    throw std::invalid_argument("ApplyColourMatrix: matrix is not channels x channels");
  auto colour = [&](int c, int r) {
    return q.colour_matrix.empty() ? float(c == r) : q.colour_matrix[c * n + r];
  };
  auto coeff = [&](int kk, int j) {
    return q.coeff_matrix.empty() ? float(kk == j) : q.coeff_matrix[kk * k + j];
  };
  DecodeMatrix d;
  d.maps = n * k, d.pp = (d.maps + kLanes - 1) / kLanes * kLanes;
  d.m.assign(static_cast<size_t>(d.maps) * d.pp, 0.0f);
  d.lo.assign(d.maps, d.pp), d.hi.assign(d.maps, 0);
  for (int p = 0; p < d.maps; ++p) {
    float* col = d.m.data() + static_cast<size_t>(p) * d.pp;
    for (int r = 0; r < n; ++r)
      for (int kk = 0; kk < k; ++kk)
        col[r * k + kk] = q.steps[p] * colour(p / k, r) * coeff(kk, p % k);
    for (int i = 0; i < d.maps; ++i)
      if (col[i] != 0.0f) d.lo[p] = std::min(d.lo[p], i), d.hi[p] = i + 1;
    d.lo[p] = std::min(d.lo[p], d.hi[p]) / kLanes * kLanes;
    d.hi[p] = (d.hi[p] + kLanes - 1) / kLanes * kLanes;
  }
  return d;
}

// Per-thread buffers: z = the block's dequantised, transformed DCT values of every output map
// (frequency-major, z[f * pp + p], raster f = v * 8 + u, zero between blocks); t = after the
// column pass (t[(y * 8 + u) * pp + p]); row = one decoded pixel row (row[x * pp + p]).
struct Scratch {
  void Resize(int pp) {
    if (z.size() != 64u * pp) z.assign(64 * pp, 0.0f), t.resize(64 * pp), row.resize(8 * pp);
  }
  std::vector<float> z, t, row;
};

// dst[i] += w * src[i] for i in [lo, hi).
inline void Axpy(float w, const float* __restrict src, float* __restrict dst, int lo, int hi) {
  for (int i = lo; i < hi; ++i) dst[i] += w * src[i];
}

// Adds the values through the decode matrix into s->z; returns the bit set of the raster
// frequencies that received a value.
uint64_t Gather(const DecodeMatrix& d, const BlockValue* values, size_t count, Scratch* s) {
  const auto& zz = ZigZagOrder();
  uint64_t used = 0;
  for (size_t i = 0; i < count; ++i) {
    const BlockValue& v = values[i];
    const int f = zz[v.zigzag];
    used |= uint64_t{1} << f;
    Axpy(static_cast<float>(v.value), d.m.data() + static_cast<size_t>(v.map) * d.pp,
         s->z.data() + f * d.pp, d.lo[v.map], d.hi[v.map]);
  }
  return used;
}

// Four floats in one SIMD register (GCC/Clang vector extension: SSE on x86-64, NEON on ARM).
typedef float Vec4 __attribute__((vector_size(16)));

inline Vec4 Load4(const float* p) {
  Vec4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void Store4(float* p, Vec4 v) { std::memcpy(p, &v, sizeof(v)); }

// Inverse DCT of every map of s->z (frequencies in `used`) and store into block (bx, by) of `out`,
// zero outside the mask; clears s->z for the next block. Column pass across maps (4 at a time, the
// 8 output rows in registers), then the row pass per map with the 8 pixels of a row in registers.
void Store(const DecodeMatrix& d, uint64_t used, int bx, int by, const PixelMask* mask, Scratch* s,
           ShMaps* out) {
  const float* c = DctBasisMatrix();
  const int pp = d.pp;
  int rows[8], cols[8], n_rows = 0, n_cols = 0;  // frequency rows v / columns u with a value
  for (int i = 0; i < 8; ++i) {
    if (used >> (8 * i) & 0xFF) rows[n_rows++] = i;
    if (used & (uint64_t{0x0101010101010101} << i)) cols[n_cols++] = i;
  }
  // Column pass: t[y][u] = sum_v C[v][y] z[v][u].
  for (int j = 0; j < n_cols; ++j)
    for (int p = 0; p < pp; p += 4) {
      Vec4 acc[8] = {};
      for (int i = 0; i < n_rows; ++i) {
        const Vec4 z = Load4(s->z.data() + (rows[i] * 8 + cols[j]) * pp + p);
        for (int y = 0; y < 8; ++y) acc[y] += c[rows[i] * 8 + y] * z;
      }
      for (int y = 0; y < 8; ++y) Store4(s->t.data() + (y * 8 + cols[j]) * pp + p, acc[y]);
    }
  // Row pass: pixel x of row y = sum_u t[y][u] C[u][x], pixels 0-3 and 4-7 in two registers.
  Vec4 c_lo[8], c_hi[8];
  for (int j = 0; j < n_cols; ++j)
    c_lo[j] = Load4(c + cols[j] * 8), c_hi[j] = Load4(c + cols[j] * 8 + 4);
  const int width = out->width();
  const int ny = std::min(8, out->height() - by * 8), nx = std::min(8, width - bx * 8);
  for (int y = 0; y < ny; ++y) {
    const size_t first = static_cast<size_t>(by * 8 + y) * width + bx * 8;
    bool keep[8], all = nx == 8;
    for (int x = 0; x < nx; ++x) all &= keep[x] = mask == nullptr || (*mask)[first + x];
    const float* t = s->t.data() + y * 8 * pp;
    for (int p = 0; p < d.maps; ++p) {
      Vec4 lo = {}, hi = {};
      for (int j = 0; j < n_cols; ++j) {
        const float w = t[cols[j] * pp + p];
        lo += w * c_lo[j], hi += w * c_hi[j];
      }
      float* dst = out->coeffs.plane(p) + first;
      if (all) {
        Store4(dst, lo), Store4(dst + 4, hi);
      } else {
        for (int x = 0; x < nx; ++x) dst[x] = keep[x] ? (x < 4 ? lo[x] : hi[x - 4]) : 0.0f;
      }
    }
  }
  for (int f = 0; f < kDctBlockCoeffs; ++f)
    if (used >> f & 1) std::fill_n(s->z.data() + f * pp, pp, 0.0f);
}

// Appends the nonzero values of block b of q (map, then zig-zag order) to *out.
void BlockValues(const QuantisedMaps& q, int b, std::vector<BlockValue>* out) {
  out->clear();
  for (int p = 0; p < q.map_count(); ++p) {
    const int32_t* src = q.maps[p].data() + static_cast<size_t>(b) * kDctBlockCoeffs;
    for (int g = 0; g < kDctBlockCoeffs; g += kGroupValues) {
      int32_t any = 0;
      for (int i = g; i < g + kGroupValues; ++i) any |= src[i];
      if (any == 0) continue;
      for (int i = g; i < g + kGroupValues; ++i)
        if (src[i] != 0)
          out->push_back({static_cast<uint16_t>(p), static_cast<uint8_t>(i), src[i]});
    }
  }
}

}  // namespace

struct BlockDecoder::Impl {
  DecodeMatrix d;
  const PixelMask* mask = nullptr;
};

BlockDecoder::BlockDecoder(const QuantisedMaps& q, const PixelMask* mask)
    : impl_(std::make_unique<Impl>()) {
  if (mask != nullptr && mask->size() != static_cast<size_t>(q.width) * q.height)
    throw std::invalid_argument("codec: mask size does not match the maps");
  if (q.steps.size() != static_cast<size_t>(q.map_count()))
    throw std::invalid_argument("DecodeShMaps: one step per map is needed");
  impl_->d = MakeDecodeMatrix(q);
  impl_->mask = mask;
}

BlockDecoder::~BlockDecoder() = default;

void BlockDecoder::Decode(int bx, int by, const BlockValue* values, size_t count,
                          ShMaps* out) const {
  if (count == 0) return;
  thread_local Scratch s;
  s.Resize(impl_->d.pp);
  const uint64_t used = Gather(impl_->d, values, count, &s);
  Store(impl_->d, used, bx, by, impl_->mask, &s, out);
}

ShMaps DecodeShMaps(const QuantisedMaps& q, const PixelMask* mask, int threads) {
  const BlockDecoder decoder(q, mask);
  ShMaps out(q.width, q.height, q.channels, q.lmax);
  const int jobs_x = (q.blocks_x() + kJobBlocks - 1) / kJobBlocks;
  ParallelFor(q.blocks_y() * jobs_x, threads, [&](int job) {
    const int by = job / jobs_x, bx0 = job % jobs_x * kJobBlocks;
    std::vector<BlockValue> values;
    for (int bx = bx0; bx < std::min(q.blocks_x(), bx0 + kJobBlocks); ++bx) {
      const int b = by * q.blocks_x() + bx;
      if (!q.coded_blocks[b]) continue;
      BlockValues(q, b, &values);
      decoder.Decode(bx, by, values.data(), values.size(), &out);
    }
  });
  return out;
}

}  // namespace pif
