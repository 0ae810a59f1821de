// What the PCD and PLY readers share: file access, number parsing, LZF and messages.
#include "cloud_reader.h"

#include <pcl/PCLPointField.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <type_traits>

namespace pcl_ipd_cli {
namespace reader_detail {
namespace {

using Field = pcl::PCLPointField;

constexpr std::size_t kBufferSize = std::size_t{1} << 16;

std::string cannotRead(const std::string& path, int error) {
  return reader_detail::cannotRead(path, std::string(std::strerror(error)));
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/// from_chars takes no leading '+', which text formats do write.
std::string_view dropPlus(std::string_view s) {
  if (s.size() > 1 && s.front() == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

/// Out-of-range values become +-inf or a subnormal/zero, as strtod makes them, rather than an
/// error: the file is readable, its value is just extreme.
bool parseDoubleLoose(std::string_view s, double& v) {
  const std::string copy(s); // strtod needs a terminator
  char* end = nullptr;
  errno = 0;
  v = std::strtod(copy.c_str(), &end);
  return end == copy.c_str() + copy.size() && !copy.empty() && !isSpace(copy.front());
}

template <typename F> bool parseFloat(std::string_view s, F& v) {
  s = dropPlus(s);
  const char* first = s.data();
  const char* last = first + s.size();
  const auto r = std::from_chars(first, last, v);
  if (r.ptr != last || s.empty()) return false;
  if (r.ec == std::errc()) return true;
  if (r.ec != std::errc::result_out_of_range) return false;
  double d = 0;
  if (!parseDoubleLoose(s, d)) return false;
  v = static_cast<F>(d);
  return true;
}

template <typename T> bool parseInteger(std::string_view s, T& v) {
  s = dropPlus(s);
  using Wide = std::conditional_t<std::is_signed_v<T>, std::int64_t, std::uint64_t>;
  Wide w = 0;
  const char* first = s.data();
  const char* last = first + s.size();
  const auto r = std::from_chars(first, last, w);
  if (r.ec == std::errc() && r.ptr == last && !s.empty()) {
    if (w < static_cast<Wide>(std::numeric_limits<T>::min()) ||
        w > static_cast<Wide>(std::numeric_limits<T>::max()))
      return false;
    v = static_cast<T>(w);
    return true;
  }
  // Some writers print integer properties as "255.000000".
  double d = 0;
  if (!parseFloat(s, d) || !std::isfinite(d) || d != std::floor(d)) return false;
  // T's max may round up as a double (2^63 for int64): the bound is exclusive, 2 * (max/2 + 1).
  const double above = 2.0 * static_cast<double>(std::numeric_limits<T>::max() / 2 + 1);
  if (d < static_cast<double>(std::numeric_limits<T>::min()) || d >= above) return false;
  v = static_cast<T>(d);
  return true;
}

template <typename T> bool parseInto(std::string_view s, std::uint8_t* dst) {
  T v{};
  bool ok = false;
  if constexpr (std::is_floating_point_v<T>)
    ok = parseFloat(s, v);
  else
    ok = parseInteger(s, v);
  if (ok) std::memcpy(dst, &v, sizeof v);
  return ok;
}

} // namespace

// --- Input ----------------------------------------------------------------------------------

Input::~Input() {
  if (fd_ >= 0) ::close(fd_);
}

std::string Input::open(const std::string& path) {
  // stat first: opening a FIFO would block and some devices act on open.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return cannotRead(path, errno);
  if (!S_ISREG(st.st_mode)) return problem(path, "not a regular file");
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) return cannotRead(path, errno);
  // The path may have been swapped for something else since the stat.
  if (::fstat(fd_, &st) != 0) return cannotRead(path, errno);
  if (!S_ISREG(st.st_mode)) return problem(path, "not a regular file");
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
  size_ = static_cast<std::uint64_t>(st.st_size);
  return {};
}

bool Input::fill() {
  if (fd_ < 0) return false;
  if (buf_.empty()) buf_.resize(kBufferSize);
  if (pos_ > 0) {
    // Keep the unread tail: a token may straddle two reads.
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    base_ += pos_;
    end_ -= pos_;
    pos_ = 0;
  }
  if (end_ == buf_.size()) return false;
  for (;;) {
    const ssize_t n = ::read(fd_, buf_.data() + end_, buf_.size() - end_);
    if (n > 0) {
      end_ += static_cast<std::size_t>(n);
      return true;
    }
    if (n == 0) return false;
    if (errno == EINTR) continue;
    error_ = std::strerror(errno);
    return false;
  }
}

Input::Status Input::line(std::string& out, std::size_t max_length) {
  out.clear();
  for (;;) {
    const char* begin = buf_.data() + pos_;
    const std::size_t avail = end_ - pos_;
    const auto* nl = avail ? static_cast<const char*>(std::memchr(begin, '\n', avail)) : nullptr;
    const std::size_t take = nl ? static_cast<std::size_t>(nl - begin) : avail;
    if (out.size() + take > max_length) return Status::TooLong;
    out.append(begin, take);
    pos_ += take;
    if (nl) {
      ++pos_;
      if (!out.empty() && out.back() == '\r') out.pop_back();
      return Status::Ok;
    }
    if (!fill()) {
      if (!error_.empty()) return Status::End;
      if (!out.empty() && out.back() == '\r') out.pop_back();
      return out.empty() ? Status::End : Status::Ok;
    }
  }
}

Input::Status Input::token(std::string_view& out, std::size_t max_length) {
  // A token must fit in the buffer, which fill() keeps it in.
  max_length = std::min(max_length, kBufferSize - 1);
  for (;;) {
    while (pos_ < end_ && isSpace(buf_[pos_])) ++pos_;
    if (pos_ < end_) break;
    if (!fill()) return Status::End;
  }
  std::size_t len = 0;
  for (;;) {
    while (pos_ + len < end_ && !isSpace(buf_[pos_ + len])) ++len;
    if (len > max_length) return Status::TooLong;
    if (pos_ + len < end_) break;
    if (!fill()) {
      if (!error_.empty()) return Status::End;
      break; // the token ends with the file
    }
  }
  out = std::string_view(buf_.data() + pos_, len);
  pos_ += len;
  return Status::Ok;
}

bool Input::read(void* dst, std::size_t n) {
  auto* d = static_cast<char*>(dst);
  for (;;) {
    const std::size_t take = std::min(n, end_ - pos_);
    if (take) std::memcpy(d, buf_.data() + pos_, take);
    pos_ += take;
    d += take;
    n -= take;
    if (n == 0) return true;
    if (n >= kBufferSize) break;
    if (!fill()) return false;
  }
  // Large blocks go straight into dst.
  base_ += end_;
  pos_ = end_ = 0;
  while (n > 0) {
    const ssize_t r = ::read(fd_, d, std::min<std::size_t>(n, std::size_t{1} << 30));
    if (r > 0) {
      d += r;
      n -= static_cast<std::size_t>(r);
      base_ += static_cast<std::uint64_t>(r);
    } else if (r == 0) {
      return false;
    } else if (errno != EINTR) {
      error_ = std::strerror(errno);
      return false;
    }
  }
  return true;
}

bool Input::skip(std::uint64_t n) {
  if (n > remaining()) return false;
  const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(n, end_ - pos_));
  pos_ += take;
  n -= take;
  if (n == 0) return true;
  base_ += end_;
  pos_ = end_ = 0;
  if (::lseek(fd_, static_cast<off_t>(n), SEEK_CUR) < 0) {
    error_ = std::strerror(errno);
    return false;
  }
  base_ += n;
  return true;
}

// --- LZF ----------------------------------------------------------------------------------------
// A control byte below 32 starts a run of ctrl + 1 literal bytes. Otherwise its top three bits
// are a length (7: add the next byte) and, with the following byte, a distance back into the
// output: copy length + 2 bytes from distance + 1 bytes back, overlapping allowed.

std::size_t lzfDecompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out,
                          std::size_t out_size) {
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (len > in_size - ip || len > out_size - op) return kLzfCorrupt;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_size) return kLzfCorrupt;
      len += in[ip++];
    }
    if (ip >= in_size) return kLzfCorrupt;
    const std::size_t distance = ((static_cast<std::size_t>(ctrl & 0x1f) << 8) | in[ip++]) + 1;
    len += 2;
    if (distance > op || len > out_size - op) return kLzfCorrupt;
    for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - distance];
  }
  return op;
}

// --- numbers and messages
// -------------------------------------------------------------------------

bool parseCount(std::string_view s, std::uint64_t& value) {
  if (s.empty()) return false;
  std::uint64_t v = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return false;
    if (!multiply(v, 10, v) || !add(v, static_cast<std::uint64_t>(c - '0'), v)) return false;
  }
  value = v;
  return true;
}

bool parseValue(std::string_view s, std::uint8_t datatype, std::uint8_t* dst) {
  switch (datatype) {
  case Field::BOOL: {
    if (s != "0" && s != "1") return false;
    *dst = s == "1" ? 1 : 0;
    return true;
  }
  case Field::INT8:
    return parseInto<std::int8_t>(s, dst);
  case Field::UINT8:
    return parseInto<std::uint8_t>(s, dst);
  case Field::INT16:
    return parseInto<std::int16_t>(s, dst);
  case Field::UINT16:
    return parseInto<std::uint16_t>(s, dst);
  case Field::INT32:
    return parseInto<std::int32_t>(s, dst);
  case Field::UINT32:
    return parseInto<std::uint32_t>(s, dst);
  case Field::INT64:
    return parseInto<std::int64_t>(s, dst);
  case Field::UINT64:
    return parseInto<std::uint64_t>(s, dst);
  case Field::FLOAT32:
    return parseInto<float>(s, dst);
  case Field::FLOAT64:
    return parseInto<double>(s, dst);
  default:
    return false;
  }
}

std::size_t datatypeSize(std::uint8_t datatype) {
  switch (datatype) {
  case Field::BOOL:
  case Field::INT8:
  case Field::UINT8:
    return 1;
  case Field::INT16:
  case Field::UINT16:
    return 2;
  case Field::INT32:
  case Field::UINT32:
  case Field::FLOAT32:
    return 4;
  case Field::INT64:
  case Field::UINT64:
  case Field::FLOAT64:
    return 8;
  default:
    return 0;
  }
}

std::string printable(std::string_view s, std::size_t max_length) {
  std::string out;
  const bool cut = s.size() > max_length;
  if (cut) s = s.substr(0, max_length);
  out.reserve(s.size() + 3);
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : '?';
  }
  if (cut) out += "...";
  return out;
}

std::string problem(const std::string& path, const std::string& what) {
  return "'" + printable(path, std::string::npos) + "': " + what;
}

std::string cannotRead(const std::string& path, const std::string& reason) {
  return "cannot read '" + printable(path, std::string::npos) + "': " + reason;
}

std::string interrupted(const std::string& path) {
  return "reading '" + printable(path, std::string::npos) + "' was interrupted";
}

} // namespace reader_detail

std::string forEachPointChunk(
    const std::string& path, const PointRecords& records, std::size_t chunk,
    const std::function<void(std::uint64_t first, const std::vector<double>& xyz)>& each,
    const std::atomic<bool>* cancel, std::uint64_t begin, std::uint64_t end) {
  using namespace reader_detail;
  end = std::min(end, records.count);
  if (begin >= end) return {};
  Input in;
  if (std::string e = in.open(path); !e.empty()) return e;
  // The header was checked against the file's size: this cannot overflow.
  if (!in.skip(records.data_offset + begin * records.record_bytes))
    return problem(path, "the file is shorter than its header");
  chunk = static_cast<std::size_t>(
      std::clamp<std::uint64_t>(end - begin, 1, std::max<std::size_t>(chunk, 1)));
  std::vector<std::uint8_t> raw(chunk * records.record_bytes);
  std::vector<double> xyz;
  for (std::uint64_t first = begin; first < end; first += chunk) {
    if (cancelled(cancel)) return interrupted(path);
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, end - first));
    if (!in.read(raw.data(), n * records.record_bytes))
      return in.error().empty() ? problem(path, "the file ended while its data was read")
                                : cannotRead(path, in.error());
    xyz.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        const std::uint8_t* src = raw.data() + i * records.record_bytes + records.offset[a];
        if (records.datatype[a] == pcl::PCLPointField::FLOAT64) {
          std::memcpy(&xyz[3 * i + a], src, sizeof(double));
        } else {
          float f;
          std::memcpy(&f, src, sizeof f);
          xyz[3 * i + a] = f;
        }
      }
    each(first, xyz);
  }
  return {};
}

} // namespace pcl_ipd_cli
