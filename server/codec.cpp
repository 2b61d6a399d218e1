#include "codec.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <system_error>
#include <type_traits>
#include <vector>

namespace tlqr::server {

namespace {

template <class T>
concept HasFields = requires(T& t) { T::VisitFields(t, [](const char*, auto&, const auto&...) {}); };

/// Where an Encoder writes: a string, or a running hash (RequestDigest).
class Digest {
 public:
  void append(const char* data, std::size_t n) {
    std::size_t i = 0;
    for (; fill_ == 0 && i + 8 <= n; i += 8) {  // whole words
      std::memcpy(&tail_, data + i, 8);
      Word();
    }
    for (; i < n; ++i) {
      tail_ |= static_cast<std::uint64_t>(static_cast<unsigned char>(data[i])) << (8 * fill_);
      if (++fill_ == 8) Word();
    }
  }
  void append(const std::string& s) { append(s.data(), s.size()); }
  std::string Finish() {
    const std::uint64_t length = bytes_ + fill_;
    if (fill_ > 0) Word();
    Mix(a_, length);
    Mix(b_, ~length);
    std::uint64_t out[2] = {Avalanche(a_ ^ Avalanche(b_)), Avalanche(b_ + 0x9e3779b97f4a7c15ULL * a_)};
    return std::string(reinterpret_cast<const char*>(out), sizeof out);
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
  static std::uint64_t Avalanche(std::uint64_t x) {  // splitmix64 finalizer
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }
  static void Mix(std::uint64_t& h, std::uint64_t w) { h = Rotl(h ^ (w * 0x87c37b91114253d5ULL), 31) * 0x4cf5ad432745937fULL; }
  void Word() {
    Mix(a_, tail_);
    Mix(b_, Rotl(tail_, 17) ^ 0xff51afd7ed558ccdULL);
    b_ += a_;
    bytes_ += 8;
    tail_ = 0;
    fill_ = 0;
  }
  std::uint64_t a_ = 0x243f6a8885a308d3ULL, b_ = 0x13198a2e03707344ULL, tail_ = 0, bytes_ = 0;
  int fill_ = 0;
};

template <class Out = std::string>
class Encoder {
 public:
  // A field of a list (VisitFields); its attributes do not matter here.
  template <class T, class... A>
  void operator()(const char*, const T& value, const A&...) { Put(value); }

  void Put(Status v) { Raw(static_cast<std::int64_t>(v)); }
  void Put(bool v) { Raw(static_cast<std::uint8_t>(v)); }
  void Put(int v) { Raw(static_cast<std::int64_t>(v)); }
  void Put(long v) { Raw(static_cast<std::int64_t>(v)); }
  void Put(double v) { Raw(v); }
  void Put(const std::string& s) {
    Raw(static_cast<std::uint64_t>(s.size()));
    out_.append(s);
  }
  void Put(const Eigen::MatrixXd& m) {
    Raw(static_cast<std::int64_t>(m.rows()));
    Raw(static_cast<std::int64_t>(m.cols()));
    out_.append(reinterpret_cast<const char*>(m.data()), sizeof(double) * m.size());
  }
  void Put(const MatrixSequence& s) {
    Raw(static_cast<std::uint64_t>(s.size()));
    Raw(static_cast<std::int64_t>(s.rows()));
    Raw(static_cast<std::int64_t>(s.cols()));
    out_.append(reinterpret_cast<const char*>(s.data()), sizeof(double) * s.values());
  }
  template <class T>
  void Put(const std::vector<T>& v) {
    Raw(static_cast<std::uint64_t>(v.size()));
    if constexpr (std::is_same_v<T, double>) {
      out_.append(reinterpret_cast<const char*>(v.data()), sizeof(double) * v.size());
    } else {
      for (const auto& x : v) Put(x);
    }
  }
  template <class T>
  void Put(const std::optional<T>& v) {
    Put(v.has_value());
    if (v) Put(*v);
  }
  void Put(const std::map<std::string, double>& m) {
    Raw(static_cast<std::uint64_t>(m.size()));
    for (const auto& [k, x] : m) {
      Put(k);
      Put(x);
    }
  }
  template <HasFields T>
  void Put(const T& s) {
    T::VisitFields(s, *this);
  }

  template <class T>
  void Raw(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  Out take() { return std::move(out_); }

 private:
  Out out_;
};

class Decoder {
 public:
  explicit Decoder(std::string_view in) : in_(in) {}

  template <class T, class... A>
  void operator()(const char*, T& value, const A&...) { Get(value); }

  void Get(Status& v) {
    const auto code = Raw<std::int64_t>();
    if (code < 0 || code > static_cast<std::int64_t>(Status::kInternalError))
      throw CodecError("worker frame: bad status");
    v = static_cast<Status>(code);
  }
  void Get(bool& v) { v = Raw<std::uint8_t>() != 0; }
  void Get(int& v) { v = static_cast<int>(Raw<std::int64_t>()); }
  void Get(long& v) { v = static_cast<long>(Raw<std::int64_t>()); }
  void Get(double& v) { v = Raw<double>(); }
  void Get(std::string& s) {
    const auto n = Size(1);
    s.assign(Bytes(n), n);
  }
  void Get(Eigen::MatrixXd& m) {
    const auto rows = Raw<std::int64_t>(), cols = Raw<std::int64_t>();
    if (rows < 0 || cols < 0 || (rows > 0 && cols > static_cast<std::int64_t>(Left() / 8 / rows))) {
      throw CodecError("worker frame: bad matrix size");
    }
    m.resize(rows, cols);
    std::memcpy(m.data(), Bytes(sizeof(double) * m.size()), sizeof(double) * m.size());
  }
  void Get(MatrixSequence& s) {
    const auto count = Raw<std::uint64_t>();
    const auto rows = Raw<std::int64_t>(), cols = Raw<std::int64_t>();
    if (rows < 0 || cols < 0 || rows > (1 << 20) || cols > (1 << 20) || (rows * cols == 0 && count != 0) ||
        (rows * cols > 0 && count > Left() / 8 / static_cast<std::uint64_t>(rows * cols))) {
      throw CodecError("worker frame: bad matrix sequence size");
    }
    const std::size_t n = static_cast<std::size_t>(count) * static_cast<std::size_t>(rows * cols);
    s = MatrixSequence(count, static_cast<int>(rows), static_cast<int>(cols));
    std::memcpy(s.data(), Bytes(sizeof(double) * n), sizeof(double) * n);  // the frame is unaligned
  }
  template <class T>
  void Get(std::vector<T>& v) {
    const auto n = Size(std::is_same_v<T, double> ? sizeof(double) : 1);
    v.resize(n);
    if constexpr (std::is_same_v<T, double>) {
      std::memcpy(v.data(), Bytes(sizeof(double) * n), sizeof(double) * n);
    } else {
      for (auto& x : v) Get(x);
    }
  }
  template <class T>
  void Get(std::optional<T>& v) {
    bool has = false;
    Get(has);
    if (!has) {
      v.reset();
      return;
    }
    v.emplace();
    Get(*v);
  }
  void Get(std::map<std::string, double>& m) {
    const auto n = Size(16);
    m.clear();
    for (size_t i = 0; i < n; ++i) {
      std::string k;
      double x = 0;
      Get(k);
      Get(x);
      m[k] = x;
    }
  }
  template <HasFields T>
  void Get(T& s) {
    T::VisitFields(s, *this);
  }

  template <class T>
  T Raw() {
    T v;
    std::memcpy(&v, Bytes(sizeof(T)), sizeof(T));
    return v;
  }
  void ExpectEnd() const {
    if (pos_ != in_.size()) throw CodecError("worker frame: trailing bytes");
  }

 private:
  size_t Left() const { return in_.size() - pos_; }
  // A count of items of at least `item_bytes` each, checked against what is left.
  size_t Size(size_t item_bytes) {
    const auto n = Raw<std::uint64_t>();
    if (n > Left() / item_bytes) throw CodecError("worker frame: bad length");
    return static_cast<size_t>(n);
  }
  const char* Bytes(size_t n) {
    if (n > Left()) throw CodecError("worker frame: truncated");
    const char* p = in_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::string_view in_;
  size_t pos_ = 0;
};

constexpr std::uint8_t kJobTag = 'J';
constexpr std::uint8_t kPlanTag = 'P';

void ExpectTag(Decoder& d, std::uint8_t tag) {
  if (d.Raw<std::uint8_t>() != tag) throw CodecError("worker frame: unexpected kind");
}

}  // namespace

std::string EncodeRequest(const Request& request) {
  Encoder<> e;
  e.Put(request);
  return e.take();
}

std::string RequestDigest(const Request& request) {
  Encoder<Digest> e;
  e.Put(request);
  return e.take().Finish();
}

Request DecodeRequest(std::string_view bytes) {
  Decoder d(bytes);
  Request r;
  d.Get(r);
  d.ExpectEnd();
  return r;
}

std::string EncodePlan(const Plan& plan) {
  Encoder<> e;
  e.Raw(kPlanTag);
  e.Put(plan);  // Plan::VisitFields
  return e.take();
}

Plan DecodePlan(std::string_view bytes) {
  Decoder d(bytes);
  ExpectTag(d, kPlanTag);
  Plan p;
  d.Get(p);
  d.ExpectEnd();
  return p;
}

std::string EncodeJob(const SolveJob& job) {
  Encoder<> e;
  e.Raw(kJobTag);
  e.Raw(static_cast<std::int64_t>(job.deadline.time_since_epoch().count()));
  e.Raw(static_cast<std::uint8_t>(job.valid ? 1 : 0));
  e.Put(job.get());
  e.Raw(static_cast<std::uint8_t>(job.hand_over ? 1 : 0));
  if (job.hand_over) e.Put(*job.hand_over);
  return e.take();
}

SolveJob DecodeJob(std::string_view bytes) {
  Decoder d(bytes);
  ExpectTag(d, kJobTag);
  SolveJob job;
  job.deadline = std::chrono::steady_clock::time_point(
      std::chrono::steady_clock::duration(d.Raw<std::int64_t>()));
  const bool validated = d.Raw<std::uint8_t>() != 0;
  d.Get(job.request);
  if (d.Raw<std::uint8_t>() != 0) {
    auto h = std::make_shared<HandOver>();
    d.Get(*h);
    job.hand_over = std::move(h);
  }
  d.ExpectEnd();
  // Validated by the front that sent it: only its problem is built here.
  if (validated) job.valid = TrustValidated(std::move(job.request));
  return job;
}

void WriteFrame(int fd, std::string_view payload) {
  const auto n = static_cast<std::uint32_t>(payload.size());
  std::string frame(reinterpret_cast<const char*>(&n), sizeof n);
  frame.append(payload);
  size_t done = 0;
  while (done < frame.size()) {
    // MSG_NOSIGNAL: a dead worker is an error here, not a SIGPIPE for the whole server.
    const ssize_t w = ::send(fd, frame.data() + done, frame.size() - done, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) throw std::system_error(errno, std::generic_category(), "worker socket write");
    done += static_cast<size_t>(w);
  }
}

namespace {

// Reads exactly n bytes; false on EOF before the first byte of a frame.
ReadStatus ReadExact(int fd, char* buf, size_t n,
                     std::optional<std::chrono::steady_clock::time_point> deadline) {
  size_t done = 0;
  while (done < n) {
    int timeout_ms = -1;
    if (deadline) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(
          *deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return ReadStatus::kTimeout;
      timeout_ms = static_cast<int>(std::min<long long>(left.count(), 1 << 30));
    }
    pollfd p{fd, POLLIN, 0};
    const int rc = ::poll(&p, 1, timeout_ms);
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0) throw std::system_error(errno, std::generic_category(), "worker socket poll");
    if (rc == 0) continue;  // re-check the deadline
    const ssize_t r = ::read(fd, buf + done, n - done);
    if (r < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (r < 0) {
      if (errno == ECONNRESET) return ReadStatus::kClosed;
      throw std::system_error(errno, std::generic_category(), "worker socket read");
    }
    if (r == 0) return ReadStatus::kClosed;
    done += static_cast<size_t>(r);
  }
  return ReadStatus::kOk;
}

}  // namespace

ReadStatus ReadFrame(int fd, std::string& payload,
                     std::optional<std::chrono::steady_clock::time_point> deadline) {
  std::uint32_t n = 0;
  ReadStatus s = ReadExact(fd, reinterpret_cast<char*>(&n), sizeof n, deadline);
  if (s != ReadStatus::kOk) return s;
  if (n > kMaxFrameBytes) throw CodecError("worker frame: too large");
  payload.resize(n);
  return ReadExact(fd, payload.data(), n, deadline);
}

}  // namespace tlqr::server
