#include "src/core/checkpoint.h"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "src/core/atomic_file.h"

namespace silo {
namespace {

constexpr char kMagic[8] = {'S', 'I', 'L', 'O', 'C', 'K', 'P', 'T'};
constexpr std::uint64_t kFormatVersion = 1;

void put_u64(std::string& out, std::uint64_t v) {
  char b[8];
  for (int k = 0; k < 8; ++k) b[k] = static_cast<char>((v >> (8 * k)) & 0xff);
  out.append(b, 8);
}

std::uint64_t get_u64(const std::string& in, std::size_t pos) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[pos + k])) << (8 * k);
  return v;
}

}  // namespace

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

void CheckpointWriter::u64(std::uint64_t v) { put_u64(bytes_, v); }

void CheckpointWriter::f64(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, 8);
  u64(bits);
}

void CheckpointWriter::text(const std::string& s) {
  u64(s.size());
  bytes_ += s;
}

void CheckpointWriter::doubles(const std::vector<double>& v) {
  u64(v.size());
  for (double d : v) f64(d);
}

void CheckpointWriter::u32s(const std::vector<std::uint32_t>& v) {
  u64(v.size());
  for (auto d : v) u64(d);
}

void CheckpointWriter::write_file(const std::string& path, const std::string& fingerprint) const {
  std::string out(kMagic, 8);
  put_u64(out, kFormatVersion);
  put_u64(out, fingerprint.size());
  out += fingerprint;
  put_u64(out, bytes_.size());
  out += bytes_;
  put_u64(out, fnv1a(out));
  write_file_atomically(path, out);
}

CheckpointReader::CheckpointReader(const std::string& path, const std::string& fingerprint) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open checkpoint");
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string all = buf.str();
  auto bad = [&](const std::string& why) {
    throw std::runtime_error(path + ": not a usable checkpoint: " + why +
                             "; deleting this file restarts what it held from its beginning and loses nothing else");
  };
  if (all.size() < 8 + 8 * 4 || std::memcmp(all.data(), kMagic, 8) != 0) bad("wrong magic (not a silo checkpoint)");
  if (fnv1a(all.substr(0, all.size() - 8)) != get_u64(all, all.size() - 8)) bad("checksum mismatch (truncated or corrupted)");
  if (get_u64(all, 8) != kFormatVersion) bad("format version " + std::to_string(get_u64(all, 8)) + ", expected " + std::to_string(kFormatVersion));
  const std::uint64_t flen = get_u64(all, 16);
  if (24 + flen + 8 > all.size()) bad("truncated header");
  if (all.compare(24, flen, fingerprint) != 0)
    bad("it was written for a different scenario, backend or member (fingerprint " + all.substr(24, flen) +
        ", this run is " + fingerprint + ")");
  const std::size_t p = 24 + flen;
  const std::uint64_t plen = get_u64(all, p);
  if (p + 8 + plen + 8 != all.size()) bad("payload length does not match the file size");
  bytes_ = all.substr(p + 8, plen);
}

void CheckpointReader::need(std::size_t n) const {
  if (pos_ + n > bytes_.size()) throw std::runtime_error(path_ + ": checkpoint payload ends early");
}

std::uint64_t CheckpointReader::u64() {
  need(8);
  const std::uint64_t v = get_u64(bytes_, pos_);
  pos_ += 8;
  return v;
}

double CheckpointReader::f64() {
  const std::uint64_t bits = u64();
  double v;
  std::memcpy(&v, &bits, 8);
  return v;
}

std::string CheckpointReader::text() {
  const std::uint64_t n = u64();
  need(n);
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}

std::vector<double> CheckpointReader::doubles() {
  const std::uint64_t n = u64();
  need(n * 8);
  std::vector<double> v(n);
  for (auto& d : v) d = f64();
  return v;
}

std::vector<std::uint32_t> CheckpointReader::u32s() {
  const std::uint64_t n = u64();
  need(n * 8);
  std::vector<std::uint32_t> v(n);
  for (auto& d : v) d = static_cast<std::uint32_t>(u64());
  return v;
}

void CheckpointReader::expect_end() const {
  if (pos_ != bytes_.size()) throw std::runtime_error(path_ + ": checkpoint has unread bytes (format mismatch)");
}

}  // namespace silo
