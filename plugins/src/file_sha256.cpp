// SHA-256 (FIPS 180-4) of a file, for the manifests' record of which plug-in library produced a
// result. Written from the standard; the round constants are computed as it defines them.
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "vehicles/plugins/loader.h"

namespace vehicles::plugins {

namespace {

using Word = std::uint32_t;

// The first 32 bits of the fractional part of root(p) of the first n primes (the standard's
// initial hash values: square roots of 8 primes; round constants: cube roots of 64 primes).
std::vector<Word> fractionBits(std::size_t n, long double exponent) {
  std::vector<Word> out;
  for (unsigned p = 2; out.size() < n; ++p) {
    bool prime = true;
    for (unsigned d = 2; d * d <= p; ++d) prime = prime && p % d != 0;
    if (!prime) continue;
    const long double root = std::pow(static_cast<long double>(p), exponent);
    out.push_back(static_cast<Word>((root - std::floor(root)) * 4294967296.0L));
  }
  return out;
}

Word rotr(Word x, int n) { return (x >> n) | (x << (32 - n)); }

class Sha256 {
 public:
  Sha256() : k_(fractionBits(64, 1.0L / 3.0L)) {
    const std::vector<Word> h = fractionBits(8, 0.5L);
    std::copy(h.begin(), h.end(), h_.begin());
  }

  void update(const unsigned char* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      block_[used_++] = data[i];
      if (used_ == 64) compress();
    }
    bits_ += 8ull * n;
  }

  std::string hex() {
    const std::uint64_t bits = bits_;
    const unsigned char one = 0x80, zero = 0;
    update(&one, 1);
    while (used_ != 56) update(&zero, 1);
    for (int i = 7; i >= 0; --i) {
      const auto byte = static_cast<unsigned char>(bits >> (8 * i));
      update(&byte, 1);
    }
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (Word w : h_) {
      for (int i = 28; i >= 0; i -= 4) out.push_back(digits[(w >> i) & 0xf]);
    }
    return out;
  }

 private:
  void compress() {
    std::array<Word, 64> w{};
    for (int t = 0; t < 16; ++t) {
      w[t] = Word(block_[4 * t]) << 24 | Word(block_[4 * t + 1]) << 16 |
             Word(block_[4 * t + 2]) << 8 | Word(block_[4 * t + 3]);
    }
    for (int t = 16; t < 64; ++t) {
      const Word s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
      const Word s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
      w[t] = w[t - 16] + s0 + w[t - 7] + s1;
    }
    std::array<Word, 8> v = h_;  // a b c d e f g h
    for (int t = 0; t < 64; ++t) {
      const Word e = v[4], a = v[0];
      const Word t1 = v[7] + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & v[5]) ^ (~e & v[6])) +
                      k_[t] + w[t];
      const Word t2 =
          (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & v[1]) ^ (a & v[2]) ^ (v[1] & v[2]));
      for (int i = 7; i > 0; --i) v[i] = v[i - 1];
      v[4] += t1;
      v[0] = t1 + t2;
    }
    for (int i = 0; i < 8; ++i) h_[i] += v[i];
    used_ = 0;
  }

  std::vector<Word> k_;
  std::array<Word, 8> h_{};
  std::array<unsigned char, 64> block_{};
  std::size_t used_ = 0;
  std::uint64_t bits_ = 0;
};

}  // namespace

std::string fileSha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  Sha256 sha;
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    sha.update(reinterpret_cast<const unsigned char*>(buffer.data()),
               static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path);
  return sha.hex();
}

}  // namespace vehicles::plugins
