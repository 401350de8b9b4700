// The front README's first plan (client/examples/first_plan.cpp): the page shows the file as it
// is, and the program, built like any client, plans against a server in this process.

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>

#include "child_process.hpp"
#include "client_dds_util.hpp"
#include "temp_dir.hpp"

namespace rstar::client {
namespace {

using namespace std::chrono_literals;

constexpr std::uint32_t kDomain = 89;

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ReadmeExample, TheFrontPageShowsTheExampleAsItIs) {
  const std::string example = read_file(RSTAR_EXAMPLE_SOURCE);
  const std::string readme = read_file(std::filesystem::path(RSTAR_SOURCE_DIR) / "README.md");
  ASSERT_FALSE(example.empty());
  EXPECT_NE(readme.find("```cpp\n" + example + "```\n"), std::string::npos)
      << "README.md no longer shows " << RSTAR_EXAMPLE_SOURCE << " as it is";
}

TEST(ReadmeExample, ThePlanItMakesComesBackOk) {
  server::ServerOptions options = test::server_options(kDomain, "");
  options.partitions.clear();  // the example uses the default partition
  const auto server = test::start_server(options);

  const rstar::test::TempDir dir;
  const auto out = dir.path() / "out.txt";
  rstar::test::ChildProcess example(
      {.argv = {RSTAR_EXAMPLE, std::to_string(kDomain)}, .stdout_to = out, .stderr_to = out});
  ASSERT_TRUE(example.started()) << example.error();
  const auto status =
      example.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(test::kPatience));
  ASSERT_TRUE(status.has_value()) << "the example did not end: " << read_file(out);
  EXPECT_EQ(status->shell_code(), 0) << read_file(out);
  EXPECT_EQ(read_file(out).rfind("ok: ", 0), 0U) << read_file(out);
}

}  // namespace
}  // namespace rstar::client
