// Every DDS test has a domain of its own: reads the test sources (C++, CMake, shell) under tests/
// and fails when one DDS domain id is used by two tests, in one file or in two. Tests run in
// parallel, so two tests on one domain see each other's servers (partitions keep their samples
// apart, not their discovery traffic or their status topics).
//
// What counts as a test's domain:
//   - in C++, a std::uint32_t whose name contains "domain" (kDomain, kFirstDomain, domain) set to a
//     number or to another such name plus a number, and every use of such a name (bare, "+ N", or
//     "+ (GetParam() ? A : B)") inside a TEST / TEST_F / TEST_P body; a definition outside a test
//     body is the base of a range, not a use;
//   - "--domain", "N" and -DDOMAIN=N literals, and the domains a line "dds-domains: LIST" names
//     (LIST is "N", "N-M" or several of them, comma separated), for what the patterns cannot see
//     (a parameterised offset, a CMake argument). Such a line inside a test body counts for that
//     test; elsewhere it counts for the whole file (one test: a CMake or shell test);
//   - "dds-domains-netns: LIST" marks domains used only inside network namespaces the test makes
//     for itself (tests/netns, the security capture): their DDS traffic never reaches loopback, so
//     they are exempt from the check by design.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Use {
  std::string where;  // "file:line (test name)"
  std::string test;   // "file::test", the unit that must own its domain
};

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int line_of(const std::string& text, std::size_t pos) {
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::vector<long> parse_list(const std::string& list) {
  std::vector<long> out;
  static const std::regex item(R"((\d+)(?:\s*-\s*(\d+))?)");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), item); it != std::sregex_iterator();
       ++it) {
    const long lo = std::stol((*it)[1]);
    const long hi = (*it)[2].matched ? std::stol((*it)[2]) : lo;
    for (long d = lo; d <= hi; ++d)
      out.push_back(d);
  }
  return out;
}

// The test body (name) that contains each offset: a body starts at a TEST-like macro at the start
// of a line and ends where the next one starts or at a line that is "}" at column 0.
struct Bodies {
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  std::vector<std::string> names;
  std::string at(std::size_t pos) const {
    for (std::size_t i = 0; i < spans.size(); ++i) {
      if (pos >= spans[i].first && pos < spans[i].second) return names[i];
    }
    return {};
  }
};

Bodies bodies_of(const std::string& text) {
  Bodies b;
  static const std::regex head(R"((?:^|\n)(TEST(?:_F|_P)?\s*\(\s*(\w+)\s*,\s*(\w+)\s*\)))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), head); it != std::sregex_iterator();
       ++it) {
    const std::size_t start = static_cast<std::size_t>(it->position(1));
    std::size_t end = text.find("\n}", start);
    end = end == std::string::npos ? text.size() : end + 2;
    b.spans.emplace_back(start, end);
    b.names.push_back((*it)[2].str() + "." + (*it)[3].str());
  }
  return b;
}

class Collector {
 public:
  std::map<long, std::vector<Use>> uses;  // loopback domains
  std::map<long, std::vector<Use>> netns;

  void file(const fs::path& path, const std::string& rel) {
    const std::string text = read(path);
    const bool cpp = path.extension() == ".cpp" || path.extension() == ".hpp";
    const Bodies bodies = cpp ? bodies_of(text) : Bodies{};
    auto add = [&](long domain, std::size_t pos, bool in_netns, bool whole_file) {
      const std::string test = whole_file ? std::string() : bodies.at(pos);
      if (!whole_file && cpp && test.empty()) return;  // a helper or a range's base, not a use
      Use u{
          rel + ":" + std::to_string(line_of(text, pos)) + (test.empty() ? "" : " (" + test + ")"),
          rel + "::" + test};
      (in_netns ? netns : uses)[domain].push_back(u);
    };

    static const std::regex declared(R"(dds-domains(-netns)?:\s*([0-9][0-9,\s-]*))");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), declared);
         it != std::sregex_iterator(); ++it) {
      const auto pos = static_cast<std::size_t>(it->position());
      const bool whole = !cpp || bodies.at(pos).empty();
      for (long d : parse_list((*it)[2]))
        add(d, pos, (*it)[1].matched, whole);
    }
    static const std::regex cli(
        R"(--domain"?\s*,\s*"(\d+)\"|-DDOMAIN=(\d+)|\b(?:start_server|start_pinned_server|options_for|server_options|client_options|every_request_planned_once|Harness|Participant|make_participant|TestClient|RawClient)\s*\(\s*(\d+)\s*[,)])");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), cli);
         it != std::sregex_iterator(); ++it) {
      const std::string n = (*it)[1].matched   ? (*it)[1].str()
                            : (*it)[2].matched ? (*it)[2].str()
                                               : (*it)[3].str();
      // options_for(0, "") is a placeholder the test then overrides: domain 0 is never a test's.
      if (std::stol(n) == 0) continue;
      add(std::stol(n), static_cast<std::size_t>(it->position()), false, !cpp);
    }
    if (!cpp) return;

    // Names holding a domain, in the order the file defines and uses them.
    std::map<std::string, long> value;
    static const std::regex token(
        R"(uint32_t\s+(\w*[Dd]omain\w*)\s*=\s*(\d+|\w+)(?:\s*\+\s*(\d+))?\s*;|\b(k?\w*[Dd]omain\w*)\b(?:\s*\+\s*(?:(\d+)\b|\(\s*GetParam\(\)\s*\?\s*(\d+)\s*:\s*(\d+)\s*\)))?)");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), token);
         it != std::sregex_iterator(); ++it) {
      const auto& m = *it;
      const auto pos = static_cast<std::size_t>(m.position());
      if (m[1].matched) {
        long v = -1;
        if (std::isdigit(static_cast<unsigned char>(m[2].str()[0])) != 0) {
          v = std::stol(m[2]);
        } else if (auto base = value.find(m[2]); base != value.end()) {
          v = base->second;
        }
        if (v < 0) continue;  // e.g. kFirstDomain + static_cast<...>(GetParam()): declared instead
        if (m[3].matched) v += std::stol(m[3]);
        value[m[1]] = v;
        add(v, pos, false, false);
        continue;
      }
      const auto base = value.find(m[4]);
      if (base == value.end()) continue;
      if (m[5].matched) {
        add(base->second + std::stol(m[5]), pos, false, false);
      } else if (m[6].matched) {
        add(base->second + std::stol(m[6]), pos, false, false);
        add(base->second + std::stol(m[7]), pos, false, false);
      } else {
        const std::size_t after = pos + static_cast<std::size_t>(m.length());
        // "kFirstDomain + static_cast<...>": an offset the pattern cannot read, declared instead.
        if (text.compare(after, 3, " + ") == 0) continue;
        add(base->second, pos, false, false);
      }
    }
  }
};

Collector collect(const fs::path& tests) {
  Collector c;
  for (const auto& e : fs::recursive_directory_iterator(tests)) {
    if (!e.is_regular_file()) continue;
    const fs::path& p = e.path();
    const std::string rel = fs::relative(p, tests.parent_path()).generic_string();
    if (rel.find("/fuzz/") != std::string::npos || rel.find("/meta/") != std::string::npos)
      continue;
    const auto ext = p.extension();
    if (ext == ".cpp" || ext == ".hpp" || ext == ".sh" || ext == ".cmake" ||
        p.filename() == "CMakeLists.txt") {
      c.file(p, rel);
    }
  }
  return c;
}

}  // namespace

TEST(Domains, NoTwoDdsTestsShareADomainId) {
  const Collector c = collect(fs::path(RSTAR_SOURCE_DIR) / "tests");
  std::string report;
  for (const auto& [domain, uses] : c.uses) {
    std::set<std::string> tests;
    for (const auto& u : uses)
      tests.insert(u.test);
    if (tests.size() < 2) continue;
    report += "domain " + std::to_string(domain) + " is used by " + std::to_string(tests.size()) +
              " tests:\n";
    for (const auto& u : uses)
      report += "  " + u.where + "\n";
  }
  EXPECT_TRUE(report.empty()) << report;
  if (std::getenv("RSTAR_LIST_DOMAINS") != nullptr) {  // for choosing a free id
    for (const auto& [domain, uses] : c.uses)
      std::cout << domain << " " << uses.front().where << "\n";
  }
  // The check sees the suites it is meant to see (a pattern that stopped matching would pass).
  EXPECT_GT(c.uses.size(), 60u);
  EXPECT_TRUE(c.netns.contains(7)) << "tests/netns's shared domain 7 is declared";
}

TEST(Domains, TheCheckFindsADuplicate) {
  const fs::path dir = fs::temp_directory_path() / ("rstar-domains-" + std::to_string(::getpid()));
  fs::create_directories(dir / "tests" / "a");
  {
    std::ofstream(dir / "tests" / "a" / "one.cpp")
        << "constexpr std::uint32_t kDomain = 40;\nTEST(A, One) {\n  Harness h(kDomain + 2);\n}\n"
           "TEST(A, Two) {\n  Harness h(kDomain + (GetParam() ? 3 : 4));\n}\n";
    std::ofstream(dir / "tests" / "a" / "two.cpp")
        << "TEST(B, One) {\n  constexpr std::uint32_t kOtherDomain = 44;\n  use(kOtherDomain);\n}\n"
           "TEST(B, Two) {\n  // dds-domains: 50-51\n}\n"
           "TEST(B, Three) {\n  every_request_planned_once(46, 2);\n}\n";
    std::ofstream(dir / "tests" / "a" / "CMakeLists.txt") << "add_test(x -DDOMAIN=51)\n";
  }
  const Collector c = collect(dir / "tests");
  fs::remove_all(dir);
  ASSERT_TRUE(c.uses.contains(42));
  EXPECT_EQ(c.uses.at(42).size(), 1u);
  EXPECT_TRUE(c.uses.contains(43));
  ASSERT_TRUE(c.uses.contains(44));
  EXPECT_EQ(c.uses.at(44).size(), 3u);  // A.Two's "? 3 : 4" and B.One's definition and use
  EXPECT_FALSE(c.uses.contains(40));    // a file-level base is not a use
  EXPECT_TRUE(c.uses.contains(46));
  ASSERT_TRUE(c.uses.contains(51));
  EXPECT_EQ(c.uses.at(51).size(), 2u);
}
