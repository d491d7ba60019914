// The binary codec of checkpoints: round trips of every field kind, and refusal of every truncation,
// every single-bit flip, foreign sections and headers, and sizes that do not fit their section (without
// allocating for them).
#include "saunter/util/binary_codec.hpp"

#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "saunter/model/state_vector.hpp"

namespace saunter {
namespace {

constexpr std::string_view kMagic = "TESTmagc";

struct Pod {
  double x = 0.0;
  std::int32_t k = 0;
  float f = 0.0f;
};

// A small file: header and three sections with every kind of field.
std::string small_file() {
  std::ostringstream os;
  write_binary_header(os, kMagic, 3);
  SectionWriter a("AAAA");
  a.pod(Pod{1.5, -7, 0.25f});
  a.flag(true);
  a.flag(false);
  a.string("hello");
  a.string("");
  a.write_to(os);
  SectionWriter b("BBBB");
  Eigen::MatrixXf m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  b.array(m);
  b.array(Eigen::VectorXd::LinSpaced(4, 0.0, 1.0));
  b.array(Eigen::Matrix<double, 3, 1>(7.0, 8.0, 9.0));
  StateVector s(2);
  s << -1.0, 2.0;
  b.array(s);
  b.array(Eigen::VectorXf());  // empty
  b.write_to(os);
  SectionWriter("END.").write_to(os);
  return os.str();
}

// Reads small_file() back, checking every value.
void read_small_file(const std::string& bytes) {
  std::istringstream is(bytes);
  read_binary_header(is, kMagic, 3, "a test file");
  {
    SectionReader a(is, "AAAA");
    const Pod p = a.pod<Pod>();
    EXPECT_EQ(p.x, 1.5);
    EXPECT_EQ(p.k, -7);
    EXPECT_EQ(p.f, 0.25f);
    EXPECT_TRUE(a.flag());
    EXPECT_FALSE(a.flag());
    EXPECT_EQ(a.string(), "hello");
    EXPECT_EQ(a.string(), "");
    a.finish();
  }
  {
    SectionReader b(is, "BBBB");
    const auto m = b.array<Eigen::MatrixXf>();
    ASSERT_EQ(m.rows(), 2);
    ASSERT_EQ(m.cols(), 3);
    EXPECT_EQ(m(1, 2), 6.0f);
    EXPECT_EQ(m(0, 1), 2.0f);
    EXPECT_EQ(b.array<Eigen::VectorXd>(), Eigen::VectorXd::LinSpaced(4, 0.0, 1.0));
    EXPECT_EQ(b.array<Eigen::Vector3d>(), Eigen::Vector3d(7.0, 8.0, 9.0));
    const auto s = b.array<StateVector>();
    ASSERT_EQ(s.size(), 2);
    EXPECT_EQ(s(0), -1.0);
    EXPECT_EQ(s(1), 2.0);
    EXPECT_EQ(b.array<Eigen::VectorXf>().size(), 0);
    b.finish();
  }
  SectionReader(is, "END.").finish();
  EXPECT_EQ(is.peek(), std::char_traits<char>::eof());
}

std::string error_of(const std::string& bytes) {
  try {
    read_small_file(bytes);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(BinaryCodec, RoundTripsEveryFieldKind) {
  const std::string bytes = small_file();
  read_small_file(bytes);
  EXPECT_EQ(small_file(), bytes);  // deterministic
}

TEST(BinaryCodec, RefusesEveryTruncation) {
  const std::string bytes = small_file();
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    const std::string e = error_of(bytes.substr(0, len));
    ASSERT_NE(e.find("truncated"), std::string::npos) << "cut at " << len << ": " << e;
    ASSERT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

TEST(BinaryCodec, RefusesEverySingleBitFlip) {
  const std::string bytes = small_file();
  for (std::size_t at = 0; at < bytes.size(); ++at)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = bytes;
      bad[at] = static_cast<char>(bad[at] ^ (1 << bit));
      const std::string e = error_of(bad);
      ASSERT_NE(e, "accepted") << "byte " << at << " bit " << bit;
      ASSERT_EQ(e.find('\n'), std::string::npos) << e;
    }
}

TEST(BinaryCodec, NamesTheSectionThatIsCorrupt) {
  const std::string bytes = small_file();
  std::string bad = bytes;
  bad[24 + 20 + 3] ^= 0x01;  // inside AAAA's payload
  EXPECT_EQ(error_of(bad), "section 'AAAA' is corrupt (checksum mismatch)");
  bad = bytes;
  bad[bad.size() - 20 - 5] ^= 0x40;  // inside BBBB's payload (END. is a bare 20-byte header)
  EXPECT_EQ(error_of(bad), "section 'BBBB' is corrupt (checksum mismatch)");
  bad = bytes;
  bad[24] = 'X';  // the first tag
  EXPECT_EQ(error_of(bad), "expected section 'AAAA', found 'XAAA' (corrupt, or written by something else)");
}

TEST(BinaryCodec, RefusesAForeignOrOtherVersionHeader) {
  const std::string bytes = small_file();
  std::string bad = bytes;
  bad[0] = 'X';
  EXPECT_EQ(error_of(bad), "not a test file (bad magic number)");
  std::ostringstream v4;
  write_binary_header(v4, kMagic, 4);
  EXPECT_EQ(error_of(v4.str() + bytes.substr(24)), "format version 4, but this saunter reads version 3 only");
  // A header of the other byte order: the mark reversed, with a valid checksum.
  std::string other = bytes.substr(0, 24);
  std::swap(other[12], other[15]);
  std::swap(other[13], other[14]);
  const std::uint64_t sum = fnv1a64(other.data(), 16);
  std::memcpy(other.data() + 16, &sum, 8);
  EXPECT_EQ(error_of(other + bytes.substr(24)), "written on a machine of another byte order");
}

// A section whose length field claims far more than the stream holds fails as truncated after
// reading what is there, rather than allocating the claimed size.
TEST(BinaryCodec, AHugeLengthOnAShortStreamIsTruncatedNotAllocated) {
  std::ostringstream os;
  SectionWriter("HUGE").write_to(os);
  std::string s = os.str();
  const std::uint64_t length = std::uint64_t{1} << 50;
  std::memcpy(s.data() + 4, &length, 8);
  s += "some bytes";
  std::istringstream is(s);
  try {
    SectionReader r(is, "HUGE");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "section 'HUGE' is truncated (10 of 1125899906842624 bytes)");
  }
}

// Sizes inside an intact section (a writer that is not ours) are bounded by the section's length
// before anything is allocated.
TEST(BinaryCodec, SizesAreBoundedByTheSection) {
  auto reader = [](const SectionWriter& w) {
    std::ostringstream os;
    w.write_to(os);
    auto is = std::make_shared<std::istringstream>(os.str());
    return std::make_pair(is, SectionReader(*is, "SIZE"));
  };
  auto expect_corrupt = [](const auto& f, const std::string& what) {
    try {
      f();
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("section 'SIZE' is corrupt"), std::string::npos) << e.what();
    }
  };
  {
    SectionWriter w("SIZE");  // a 2^31 x 2^31 float array in 20 bytes
    w.pod(std::int64_t{1} << 31);
    w.pod(std::int64_t{1} << 31);
    w.pod(std::uint32_t{4});
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.array<Eigen::MatrixXf>(); }, "huge array");
  }
  {
    SectionWriter w("SIZE");  // 9 entries for a StateVector (at most 8)
    w.array(Eigen::VectorXd::Zero(9));
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.array<StateVector>(); }, "StateVector of 9");
  }
  {
    SectionWriter w("SIZE");  // doubles read as floats
    w.array(Eigen::VectorXd::Zero(2));
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.array<Eigen::VectorXf>(); }, "scalar size");
  }
  {
    SectionWriter w("SIZE");  // a 2 x 2 matrix read as a vector
    w.array(Eigen::MatrixXd::Zero(2, 2));
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.array<Eigen::VectorXd>(); }, "shape");
  }
  {
    SectionWriter w("SIZE");
    w.pod(std::numeric_limits<std::uint64_t>::max());  // a string longer than the section
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.string(); }, "string");
  }
  {
    SectionWriter w("SIZE");
    w.pod(std::uint64_t{3});  // three 8-byte items in 8 bytes
    w.pod(std::uint64_t{0});
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.count(8); }, "count");
  }
  {
    SectionWriter w("SIZE");
    w.pod(std::uint8_t{2});
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.flag(); }, "flag");
  }
  {
    SectionWriter w("SIZE");
    w.pod(std::int32_t{1});
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    expect_corrupt([&] { (void)r.pod<double>(); }, "field past the end");
  }
  {
    SectionWriter w("SIZE");
    w.pod(std::int32_t{1});
    w.pod(std::int32_t{2});
    auto is_r = reader(w);  // no structured binding: clang 14 cannot capture one
    auto& r = is_r.second;
    (void)r.pod<std::int32_t>();
    expect_corrupt([&] { r.finish(); }, "bytes left");
  }
}

TEST(BinaryCodec, TagsAndMagicHaveTheirLengths) {
  EXPECT_THROW(SectionWriter("ABC"), std::logic_error);
  std::ostringstream os;
  EXPECT_THROW(write_binary_header(os, "short", 1), std::logic_error);
}

TEST(BinaryCodec, Fnv1aMatchesItsReferenceValues) {
  // The FNV-1a 64 test vectors of its authors (isthe.com/chongo/tech/comp/fnv).
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ULL);
}

}  // namespace
}  // namespace saunter
