/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (not installed): the numeric types of binary PLY, PCD and VTK data, read from
 * unaligned bytes of either byte order.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace pcl_consensus {
namespace io {

enum class Scalar : std::uint8_t
{
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64
};

/** Whether this machine stores numbers least significant byte first. */
inline bool
hostIsLittleEndian()
{
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

/** Bytes of one value. */
inline std::size_t
scalarSize(Scalar t)
{
  switch (t) {
    case Scalar::Int8:
    case Scalar::UInt8:
      return 1;
    case Scalar::Int16:
    case Scalar::UInt16:
      return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32:
      return 4;
    default:
      return 8;
  }
}

inline bool
isFloating(Scalar t)
{
  return t == Scalar::Float32 || t == Scalar::Float64;
}

/** A PLY type name (char/int8, uchar/uint8, short/int16, ushort/uint16, int/int32,
 * uint/uint32, float/float32, double/float64); false for anything else. */
bool plyScalar(const std::string& name, Scalar& t);

/** Copies the scalarSize(t) bytes at \a p into \a out in host order (\a swap: the data is
 * of the other byte order). The caller has checked that the bytes exist. */
inline void
loadBytes(const unsigned char* p, std::size_t n, bool swap, unsigned char* out)
{
  if (swap)
    for (std::size_t i = 0; i < n; ++i)
      out[i] = p[n - 1 - i];
  else
    std::memcpy(out, p, n);
}

/** The value at \a p as a double (exact for every type but 64-bit integers). */
inline double
loadReal(const unsigned char* p, Scalar t, bool swap)
{
  unsigned char b[8];
  loadBytes(p, scalarSize(t), swap, b);
  switch (t) {
    case Scalar::Int8: {
      std::int8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case Scalar::UInt8:
      return b[0];
    case Scalar::Int16: {
      std::int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Scalar::UInt16: {
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Scalar::Int32: {
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Scalar::UInt32: {
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Scalar::Int64: {
      std::int64_t v;
      std::memcpy(&v, b, 8);
      return static_cast<double>(v);
    }
    case Scalar::UInt64: {
      std::uint64_t v;
      std::memcpy(&v, b, 8);
      return static_cast<double>(v);
    }
    case Scalar::Float32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    default: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
}

/** The value at \a p as a float: a float32 is copied bit for bit (a NaN stays that NaN),
 * anything else is converted. */
inline float
loadFloat(const unsigned char* p, Scalar t, bool swap)
{
  if (t == Scalar::Float32) {
    unsigned char b[4];
    loadBytes(p, 4, swap, b);
    float v;
    std::memcpy(&v, b, 4);
    return v;
  }
  return static_cast<float>(loadReal(p, t, swap));
}

/** The integer at \a p; false for a floating type or a value outside long long (an
 * index or count must be an integer). */
inline bool
loadInteger(const unsigned char* p, Scalar t, bool swap, long long& v)
{
  if (isFloating(t))
    return false;
  unsigned char b[8];
  loadBytes(p, scalarSize(t), swap, b);
  if (t == Scalar::Int64) {
    std::int64_t x;
    std::memcpy(&x, b, 8);
    v = x;
    return true;
  }
  if (t == Scalar::UInt64) {
    std::uint64_t x;
    std::memcpy(&x, b, 8);
    if (x > static_cast<std::uint64_t>(std::numeric_limits<long long>::max()))
      return false;
    v = static_cast<long long>(x);
    return true;
  }
  v = static_cast<long long>(loadReal(b, t, false)); // b is in host order already
  return true;
}

} // namespace io
} // namespace pcl_consensus
