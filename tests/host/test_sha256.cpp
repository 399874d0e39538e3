// SHA-256 against the FIPS 180-4 example vectors, and a file's digest equal to its bytes'.
#include <gtest/gtest.h>

#include <fstream>

#include "gibbsflock/sha256.hpp"
#include "support/plugin_test.hpp"

using gibbsflock::sha256_file_hex;
using gibbsflock::sha256_hex;

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // 56 bytes: the padding needs a second block.
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrs"
                       "mnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, FileDigestIsTheDigestOfItsBytes) {
  const std::string path = gibbsflock::testing::temp_dir("sha") + "/bytes";
  std::string bytes;
  for (int k = 0; k < 200000; ++k) bytes += static_cast<char>((k * 7919) & 0xff);  // more than one read buffer
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_EQ(sha256_file_hex(path), sha256_hex(bytes));
  EXPECT_THROW(sha256_file_hex(path + ".missing"), std::runtime_error);
}
