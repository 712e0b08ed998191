// A results file is always whole: concurrent writers of one file (the tasks of a sweep sharing a
// settled silo, or two runs resuming one folder) each succeed, and the file holds one complete
// write, never a mixture or a torn one; no temporary is left behind.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "src/core/atomic_file.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;

TEST_CASE("concurrent_writers_of_one_file_all_succeed_and_it_holds_one_whole_write") {
  const std::string path = test::scratch_path("shared.json");
  const int writers = 8, rounds = 50;
  std::vector<std::string> contents;
  for (int w = 0; w < writers; ++w) contents.push_back(std::string(20000 + 997 * w, static_cast<char>('a' + w)));
  std::vector<int> failures(writers, 0);
  std::vector<std::thread> pool;
  for (int w = 0; w < writers; ++w)
    pool.emplace_back([&, w] {
      for (int r = 0; r < rounds; ++r) {
        try {
          write_file_atomically(path, contents[static_cast<std::size_t>(w)]);
        } catch (const std::exception&) {
          ++failures[static_cast<std::size_t>(w)];
        }
      }
    });
  for (auto& t : pool) t.join();
  for (int w = 0; w < writers; ++w) CHECK(failures[static_cast<std::size_t>(w)] == 0);
  std::ifstream in(path, std::ios::binary);
  const std::string got((std::istreambuf_iterator<char>(in)), {});
  bool whole = false;
  for (const auto& c : contents) whole = whole || got == c;
  CHECK(whole);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) ++files, (void)e;
  CHECK(files == 1);  // the temporaries were all renamed away
}

TEST_SUITE_END();
