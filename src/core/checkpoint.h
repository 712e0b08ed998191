#pragma once
// Checkpoint files: a member's whole state in binary, so that a resumed run continues bit for
// bit where it stopped. Layout: magic, format version, a fingerprint of what produced it (the
// resolved scenario, the backend, the member), the payload, and an FNV-1a checksum of all of it;
// a truncated, corrupted or foreign file is refused with a reason, never half-read.
// Doubles are stored as their 8 bytes (little-endian x86-64): exact, no decimal round trip.
#include <cstdint>
#include <string>
#include <vector>

namespace silo {

class CheckpointWriter {
 public:
  void u64(std::uint64_t v);
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v);
  void text(const std::string& s);
  void doubles(const std::vector<double>& v);
  void u32s(const std::vector<std::uint32_t>& v);

  // Writes magic, version, fingerprint, payload and checksum atomically (temp file + rename).
  void write_file(const std::string& path, const std::string& fingerprint) const;

 private:
  std::string bytes_;
};

class CheckpointReader {
 public:
  // Throws std::runtime_error naming the file and the reason when it is not a checkpoint of
  // this format, its checksum does not match, or its fingerprint is not `fingerprint`.
  CheckpointReader(const std::string& path, const std::string& fingerprint);

  std::uint64_t u64();
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64();
  std::string text();
  std::vector<double> doubles();
  std::vector<std::uint32_t> u32s();
  void expect_end() const;

 private:
  void need(std::size_t n) const;
  std::string path_;
  std::string bytes_;
  std::size_t pos_ = 0;
};

// FNV-1a, 64 bit: the checksum, and a short stable hash for fingerprints.
std::uint64_t fnv1a(const std::string& bytes);

}  // namespace silo
