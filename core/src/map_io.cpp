#include "rstar/core/map_io.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <optional>
#include <system_error>
#include <utility>

namespace rstar::core {
namespace {

namespace fs = std::filesystem;

/// "<source>:<line>: <what>", or "<source>: <what>" when no line applies.
[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  std::string message = source;
  if (line > 0) message += ":" + std::to_string(line);
  message += ": " + what;
  throw MapFormatError(message);
}
[[noreturn]] void fail(const std::string& source, const std::string& what) {
  fail(source, 0, what);
}

std::string in_quotes(std::string_view s) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "'";
  out += s.substr(0, kMaxShown);
  if (s.size() > kMaxShown) out += "...";
  out += "'";
  return out;
}

std::string describe_char(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u < 0x7f) return std::string("'") + c + "'";
  constexpr std::string_view kHex = "0123456789abcdef";
  return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 0xf];
}

std::string read_file(const fs::path& file) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) fail(file.string(), "is a directory, not a file");
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) fail(file.string(), "cannot open file");
  const std::streamoff size = in.tellg();
  if (size < 0) fail(file.string(), "cannot determine the file size");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.gcount() != static_cast<std::streamsize>(bytes.size())) fail(file.string(), "read error");
  return bytes;
}

void write_file(const fs::path& file, std::string_view text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(file.string() + ": cannot open file for writing");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

/// Splits text into lines, dropping the terminator and a trailing '\r'. A final line without
/// '\n' is still a line; a final '\n' does not start an empty one.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {}

  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  }
  /// 1-based number of the line last returned by next().
  std::size_t line() const { return line_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front()))
    s.remove_prefix(1);
  while (!s.empty() && is_space(s.back()))
    s.remove_suffix(1);
  return s;
}

/// Whitespace-separated fields of a line.
std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i]))
      ++i;
    const std::size_t start = i;
    while (i < s.size() && !is_space(s[i]))
      ++i;
    if (i > start) words.push_back(s.substr(start, i - start));
  }
  return words;
}

template <typename Int>
std::optional<Int> parse_int(std::string_view s) {
  Int value{};
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc{} || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return value;
}

std::optional<double> parse_double(std::string_view s) {
  double value = 0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc{} || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return value;
}

bool side_ok(std::int64_t side) {
  return side >= 1 && side <= Grid::kMaxSide;
}

std::string side_range() {
  return "1.." + std::to_string(Grid::kMaxSide);
}

// ---- Moving AI map -----------------------------------------------------------------------------

enum class MapChar : std::uint8_t { invalid, free, blocked };

constexpr std::array<MapChar, 256> make_map_chars() {
  std::array<MapChar, 256> table{};
  for (const char c : {'.', 'G', 'S'})
    table[static_cast<unsigned char>(c)] = MapChar::free;
  for (const char c : {'@', 'O', 'T', 'W'})
    table[static_cast<unsigned char>(c)] = MapChar::blocked;
  return table;
}
constexpr std::array<MapChar, 256> kMapChars = make_map_chars();

// ---- Scenarios
// -----------------------------------------------------------------------------------

std::vector<std::string_view> split_scen_fields(std::string_view line) {
  // Tabs are the format's separator (a map name may then hold spaces); files that use spaces
  // throughout are split on whitespace.
  if (line.find('\t') == std::string_view::npos) return split_words(line);
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    fields.push_back(trim(line.substr(start, tab == std::string_view::npos ? tab : tab - start)));
    if (tab == std::string_view::npos) break;
    start = tab + 1;
  }
  return fields;
}

std::string format_double(double v) {
  std::array<char, 64> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v);
  if (ec != std::errc{}) throw std::invalid_argument("cannot format number");
  return std::string(buffer.data(), end);
}

// ---- ROS map_server ----------------------------------------------------------------------------

std::size_t yaml_line(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? static_cast<std::size_t>(mark.line) + 1 : 0;
}

YAML::Node required_key(const YAML::Node& root, const char* key, const std::string& source) {
  YAML::Node node = root[key];
  if (!node.IsDefined() || node.IsNull())
    fail(source, std::string("missing required key '") + key + "'");
  return node;
}

std::string scalar_of(const YAML::Node& node, const char* key, const std::string& source) {
  if (!node.IsScalar())
    fail(source, yaml_line(node), std::string("'") + key + "' must be a scalar");
  return node.Scalar();
}

double number_of(const YAML::Node& node, const char* key, const std::string& source) {
  const std::string text = scalar_of(node, key, source);
  const std::optional<double> value = parse_double(trim(text));
  if (!value || !std::isfinite(*value)) {
    fail(source, yaml_line(node), std::string("'") + key + "' is not a number: " + in_quotes(text));
  }
  return *value;
}

bool bool_of(const YAML::Node& node, const char* key, const std::string& source) {
  const std::string text = scalar_of(node, key, source);
  // map_server reads negate as an integer; YAML booleans are accepted too.
  if (text == "0" || text == "false" || text == "False" || text == "FALSE") return false;
  if (text == "1" || text == "true" || text == "True" || text == "TRUE") return true;
  fail(source, yaml_line(node),
       std::string("'") + key + "' must be 0 or 1, not " + in_quotes(text));
}

struct PgmImage {
  std::int32_t width = 0;
  std::int32_t height = 0;
  std::uint32_t maxval = 0;
  std::string_view pixels;  ///< width × height bytes, row 0 first
};

PgmImage parse_pgm(std::string_view b, const std::string& source) {
  PgmImage image;
  std::size_t pos = 0;

  if (b.size() < 2 || b[0] != 'P')
    fail(source, "not a PGM image (expected the binary 'P5' header)");
  if (b[1] == '2') fail(source, "ASCII PGM (P2) is not supported; only binary PGM (P5) is");
  if (b[1] != '5') {
    fail(source, std::string("unsupported image type 'P") + b[1] + "'; only binary PGM (P5) is");
  }
  pos = 2;

  // Header tokens are separated by whitespace, and '#' starts a comment up to the end of line.
  auto next_token = [&](const char* what) -> std::uint64_t {
    while (pos < b.size()) {
      if (is_space(b[pos])) {
        ++pos;
      } else if (b[pos] == '#') {
        while (pos < b.size() && b[pos] != '\n' && b[pos] != '\r')
          ++pos;
      } else {
        break;
      }
    }
    const std::size_t start = pos;
    while (pos < b.size() && b[pos] >= '0' && b[pos] <= '9')
      ++pos;
    if (pos == start) {
      if (pos >= b.size()) fail(source, std::string("truncated PGM header: missing ") + what);
      fail(source,
           std::string("bad PGM header: expected ") + what + ", found " + describe_char(b[pos]));
    }
    if (pos - start > 9) fail(source, std::string("bad PGM header: ") + what + " is too large");
    if (pos < b.size() && !is_space(b[pos]) && b[pos] != '#') {
      fail(source,
           std::string("bad PGM header: ") + what + " is followed by " + describe_char(b[pos]));
    }
    return *parse_int<std::uint64_t>(b.substr(start, pos - start));
  };
  const std::uint64_t width = next_token("the width");
  const std::uint64_t height = next_token("the height");
  const std::uint64_t maxval = next_token("the maxval");
  if (!side_ok(static_cast<std::int64_t>(width)) || !side_ok(static_cast<std::int64_t>(height))) {
    fail(source, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                     " is outside " + side_range());
  }
  if (maxval == 0 || maxval > 65535) fail(source, "bad PGM maxval " + std::to_string(maxval));
  if (maxval > 255) {
    fail(source, "16-bit PGM (maxval " + std::to_string(maxval) +
                     ") is not supported; maxval must be <= 255");
  }
  // Exactly one whitespace character separates maxval from the pixels.
  if (pos >= b.size()) fail(source, "truncated PGM: no pixel data");
  ++pos;

  const std::size_t needed = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const std::size_t available = b.size() - pos;
  if (available < needed) {
    fail(source, "truncated PGM: expected " + std::to_string(needed) + " pixel bytes for " +
                     std::to_string(width) + "x" + std::to_string(height) + ", found " +
                     std::to_string(available));
  }
  image.width = static_cast<std::int32_t>(width);
  image.height = static_cast<std::int32_t>(height);
  image.maxval = static_cast<std::uint32_t>(maxval);
  image.pixels = b.substr(pos, needed);
  return image;
}

}  // namespace

// ---- Occupancy ---------------------------------------------------------------------------------

Grid grid_from_occupancy(std::span<const std::int8_t> values, std::int32_t width,
                         std::int32_t height, const OccupancyOptions& options) {
  if (!side_ok(width) || !side_ok(height)) {
    throw std::invalid_argument("occupancy grid size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is outside " + side_range());
  }
  const std::size_t expected = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (values.size() != expected) {
    throw std::invalid_argument("occupancy grid " + std::to_string(width) + "x" +
                                std::to_string(height) + " needs " + std::to_string(expected) +
                                " values, got " + std::to_string(values.size()));
  }
  // Branch-free per row (the compiler vectorises it), straight into the grid's rows: a grid of
  // millions of cells arrives with every request that sends one inline.
  const auto w = static_cast<std::size_t>(width);
  const std::int8_t threshold = options.occupied_threshold;
  const std::uint8_t unknown = options.unknown_is_blocked ? 1 : 0;
  // By value, and through restrict pointers: the rows are unsigned char, which may alias
  // anything, and the compiler would otherwise reload every capture after every store.
  const std::int8_t* const data = values.data();
  auto fill = [data, w, threshold, unknown](std::int32_t y, std::span<std::uint8_t> row) {
    const std::int8_t* __restrict in = data + static_cast<std::size_t>(y) * w;
    std::uint8_t* __restrict out = row.data();
    std::uint8_t out_of_range = 0;
    for (std::size_t x = 0; x < w; ++x) {
      const std::int8_t v = in[x];
      out_of_range |= static_cast<std::uint8_t>((v < -1) | (v > 100));
      // -1 (unknown) follows its own rule, whatever the threshold.
      out[x] = static_cast<std::uint8_t>(((v >= threshold) & (v >= 0)) | ((v < 0) & unknown));
    }
    if (out_of_range != 0) {
      for (std::size_t x = 0; x < w; ++x) {
        if (in[x] < -1 || in[x] > 100) {
          throw std::invalid_argument("occupancy value " + std::to_string(in[x]) + " at index " +
                                      std::to_string(static_cast<std::size_t>(y) * w + x) +
                                      " is outside -1..100");
        }
      }
    }
  };
  return Grid::from_rows(width, height, fill);
}

// ---- Moving AI map -----------------------------------------------------------------------------

Grid parse_movingai_map(std::string_view text, const std::string& source) {
  LineCursor lines(text);
  std::string_view line;

  if (!lines.next(line)) fail(source, 1, "empty file; expected 'type octile'");
  {
    const auto words = split_words(line);
    if (words.size() != 2 || words[0] != "type") {
      fail(source, lines.line(), "expected 'type octile', found " + in_quotes(line));
    }
    if (words[1] != "octile") {
      fail(source, lines.line(),
           "unsupported map type " + in_quotes(words[1]) + "; expected 'octile'");
    }
  }

  std::optional<std::int64_t> width;
  std::optional<std::int64_t> height;
  while (true) {
    if (!lines.next(line)) {
      fail(source, lines.line(), "unexpected end of file in the header; expected 'map'");
    }
    const auto words = split_words(line);
    if (words.size() == 1 && words[0] == "map") break;
    if (words.size() == 2 && (words[0] == "height" || words[0] == "width")) {
      std::optional<std::int64_t>& slot = words[0] == "height" ? height : width;
      if (slot) fail(source, lines.line(), "duplicate '" + std::string(words[0]) + "' line");
      const auto value = parse_int<std::int64_t>(words[1]);
      if (!value) {
        fail(source, lines.line(),
             std::string(words[0]) + " is not an integer: " + in_quotes(words[1]));
      }
      if (!side_ok(*value)) {
        fail(source, lines.line(),
             std::string(words[0]) + " " + std::to_string(*value) + " is outside " + side_range());
      }
      slot = *value;
      continue;
    }
    fail(source, lines.line(), "expected 'height H', 'width W' or 'map', found " + in_quotes(line));
  }
  if (!height) fail(source, lines.line(), "missing 'height' line before 'map'");
  if (!width) fail(source, lines.line(), "missing 'width' line before 'map'");
  const auto w = static_cast<std::int32_t>(*width);
  const auto h = static_cast<std::int32_t>(*height);

  // Collect the rows first so a huge declared size is refused before anything is allocated.
  const std::size_t first_row_line = lines.line() + 1;
  std::vector<std::string_view> rows;
  std::size_t content_rows = 0;  // rows up to the last non-blank line; trailing blanks are fine
  while (lines.next(line)) {
    rows.push_back(line);
    if (!trim(line).empty()) content_rows = rows.size();
  }
  rows.resize(content_rows);
  const auto declared_rows = static_cast<std::size_t>(h);
  if (rows.size() < declared_rows) {
    fail(source, first_row_line + rows.size(),
         "expected " + std::to_string(h) + " map rows, found " + std::to_string(rows.size()));
  }
  for (std::size_t r = 0; r < declared_rows; ++r) {
    if (rows[r].size() != static_cast<std::size_t>(w)) {
      fail(source, first_row_line + r,
           "row " + std::to_string(r) + " has " + std::to_string(rows[r].size()) +
               " characters, expected the declared width " + std::to_string(w));
    }
    for (std::size_t x = 0; x < rows[r].size(); ++x) {
      if (kMapChars[static_cast<unsigned char>(rows[r][x])] == MapChar::invalid) {
        fail(source, first_row_line + r,
             "column " + std::to_string(x + 1) + ": bad map character " +
                 describe_char(rows[r][x]) + " (expected one of . G S @ O T W)");
      }
    }
  }
  if (rows.size() > declared_rows) {
    fail(source, first_row_line + declared_rows,
         "more than the declared height of " + std::to_string(h) + " rows");
  }

  Grid grid(w, h);
  for (std::int32_t y = 0; y < h; ++y) {
    const std::string_view row = rows[static_cast<std::size_t>(y)];
    for (std::int32_t x = 0; x < w; ++x) {
      if (kMapChars[static_cast<unsigned char>(row[static_cast<std::size_t>(x)])] ==
          MapChar::blocked) {
        grid.set_blocked({x, y}, true);
      }
    }
  }
  return grid;
}

Grid read_movingai_map(const std::filesystem::path& file) {
  return parse_movingai_map(read_file(file), file.string());
}

std::string format_movingai_map(const Grid& grid) {
  if (grid.empty()) throw std::invalid_argument("cannot format an empty grid");
  std::string out = "type octile\nheight " + std::to_string(grid.height()) + "\nwidth " +
                    std::to_string(grid.width()) + "\nmap\n";
  out.reserve(out.size() + (static_cast<std::size_t>(grid.width()) + 1) * grid.height());
  for (std::int32_t y = 0; y < grid.height(); ++y) {
    for (std::int32_t x = 0; x < grid.width(); ++x)
      out += grid.is_free({x, y}) ? '.' : '@';
    out += '\n';
  }
  return out;
}

void write_movingai_map(const Grid& grid, const std::filesystem::path& file) {
  write_file(file, format_movingai_map(grid));
}

// ---- Scenarios ---------------------------------------------------------------------------------

std::vector<ScenarioProblem> parse_movingai_scen(std::string_view text, const std::string& source) {
  LineCursor lines(text);
  std::string_view line;
  if (!lines.next(line)) fail(source, 1, "empty file; expected 'version 1'");
  {
    const auto words = split_words(line);
    if (words.size() != 2 || words[0] != "version" || !parse_double(words[1])) {
      fail(source, lines.line(), "expected 'version 1', found " + in_quotes(line));
    }
  }

  std::vector<ScenarioProblem> problems;
  while (lines.next(line)) {
    if (trim(line).empty()) continue;
    const std::size_t n = lines.line();
    const auto fields = split_scen_fields(line);
    if (fields.size() != 9) {
      fail(source, n,
           "expected 9 fields (bucket map width height start_x start_y goal_x goal_y optimal), "
           "found " +
               std::to_string(fields.size()));
    }
    static constexpr std::array<const char*, 9> kNames = {"bucket", "map",     "width",
                                                          "height", "start_x", "start_y",
                                                          "goal_x", "goal_y",  "optimal length"};
    std::array<std::int32_t, 9> ints{};
    for (const std::size_t i : {0U, 2U, 3U, 4U, 5U, 6U, 7U}) {
      const auto value = parse_int<std::int32_t>(fields[i]);
      if (!value || *value < 0) {
        fail(source, n,
             std::string(kNames[i]) + " is not a non-negative integer: " + in_quotes(fields[i]));
      }
      ints[i] = *value;
    }
    ScenarioProblem p;
    p.bucket = ints[0];
    p.map = std::string(fields[1]);
    p.map_width = ints[2];
    p.map_height = ints[3];
    p.start = {ints[4], ints[5]};
    p.goal = {ints[6], ints[7]};
    const auto length = parse_double(fields[8]);
    if (!length || !std::isfinite(*length) || *length < 0) {
      fail(source, n, "optimal length is not a non-negative number: " + in_quotes(fields[8]));
    }
    p.optimal_length = *length;
    if (p.map.empty()) fail(source, n, "empty map name");
    // Only a '\r' can survive the line and field splitting; the writer could not write it back.
    if (p.map.find('\r') != std::string::npos) {
      fail(source, n, "map name " + in_quotes(p.map) + " holds a carriage return");
    }
    if (!side_ok(p.map_width) || !side_ok(p.map_height)) {
      fail(source, n,
           "map size " + std::to_string(p.map_width) + "x" + std::to_string(p.map_height) +
               " is outside " + side_range());
    }
    auto in_map = [&](Cell c) { return c.x < p.map_width && c.y < p.map_height; };
    if (!in_map(p.start)) fail(source, n, "start is outside the declared map size");
    if (!in_map(p.goal)) fail(source, n, "goal is outside the declared map size");
    problems.push_back(std::move(p));
  }
  return problems;
}

std::vector<ScenarioProblem> read_movingai_scen(const std::filesystem::path& file) {
  return parse_movingai_scen(read_file(file), file.string());
}

std::string format_movingai_scen(const std::vector<ScenarioProblem>& problems) {
  std::string out = "version 1\n";
  for (const ScenarioProblem& p : problems) {
    if (p.map.empty() || p.map.find_first_of("\t\r\n") != std::string::npos) {
      throw std::invalid_argument("scenario map name " + in_quotes(p.map) +
                                  " is empty or holds a tab or line break");
    }
    out += std::to_string(p.bucket) + '\t' + p.map + '\t' + std::to_string(p.map_width) + '\t' +
           std::to_string(p.map_height) + '\t' + std::to_string(p.start.x) + '\t' +
           std::to_string(p.start.y) + '\t' + std::to_string(p.goal.x) + '\t' +
           std::to_string(p.goal.y) + '\t' + format_double(p.optimal_length) + '\n';
  }
  return out;
}

void write_movingai_scen(const std::vector<ScenarioProblem>& problems,
                         const std::filesystem::path& file) {
  write_file(file, format_movingai_scen(problems));
}

// ---- ROS map_server ----------------------------------------------------------------------------

RosMapMetadata parse_ros_map_yaml(std::string_view text, const std::filesystem::path& yaml_file) {
  const std::string source = yaml_file.string();
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    fail(source, e.mark.line >= 0 ? static_cast<std::size_t>(e.mark.line) + 1 : 0,
         "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) fail(source, "expected a YAML mapping with the map_server keys");

  RosMapMetadata meta;
  try {
    const YAML::Node image = required_key(root, "image", source);
    const std::string image_name = scalar_of(image, "image", source);
    if (image_name.empty()) fail(source, yaml_line(image), "'image' is empty");
    meta.image = fs::path(image_name);
    if (meta.image.is_relative()) meta.image = yaml_file.parent_path() / meta.image;

    const YAML::Node resolution = required_key(root, "resolution", source);
    meta.resolution = number_of(resolution, "resolution", source);
    if (!(meta.resolution > 0))
      fail(source, yaml_line(resolution), "'resolution' must be positive");

    const YAML::Node origin = required_key(root, "origin", source);
    if (!origin.IsSequence() || origin.size() != 3) {
      fail(source, yaml_line(origin), "'origin' must be a list [x, y, yaw]");
    }
    meta.origin_x = number_of(origin[0], "origin", source);
    meta.origin_y = number_of(origin[1], "origin", source);
    meta.origin_yaw = number_of(origin[2], "origin", source);

    meta.negate = bool_of(required_key(root, "negate", source), "negate", source);

    const YAML::Node occupied = required_key(root, "occupied_thresh", source);
    meta.occupied_thresh = number_of(occupied, "occupied_thresh", source);
    const YAML::Node free = required_key(root, "free_thresh", source);
    meta.free_thresh = number_of(free, "free_thresh", source);
    if (meta.occupied_thresh < 0 || meta.occupied_thresh > 1) {
      fail(source, yaml_line(occupied), "'occupied_thresh' must be within 0..1");
    }
    if (meta.free_thresh < 0 || meta.free_thresh > 1) {
      fail(source, yaml_line(free), "'free_thresh' must be within 0..1");
    }
    if (meta.free_thresh > meta.occupied_thresh) {
      fail(source, yaml_line(free), "'free_thresh' is greater than 'occupied_thresh'");
    }

    if (const YAML::Node mode = root["mode"]; mode.IsDefined() && !mode.IsNull()) {
      meta.mode = scalar_of(mode, "mode", source);
      if (meta.mode != "trinary" && meta.mode != "scale" && meta.mode != "raw") {
        fail(source, yaml_line(mode),
             "unknown mode " + in_quotes(meta.mode) + " (map_server knows trinary, scale, raw)");
      }
      // Scale mode divides by the band between the thresholds.
      if (meta.mode == "scale" && !(meta.free_thresh < meta.occupied_thresh)) {
        fail(source, yaml_line(free),
             "'free_thresh' must be below 'occupied_thresh' in scale mode");
      }
    }
  } catch (const YAML::Exception& e) {
    fail(source, e.mark.line >= 0 ? static_cast<std::size_t>(e.mark.line) + 1 : 0, e.msg);
  }
  return meta;
}

RosOccupancy parse_ros_occupancy(const RosMapMetadata& metadata, std::string_view pgm) {
  RosOccupancy map;
  map.metadata = metadata;
  const std::string source = metadata.image.string();
  // Metadata a caller built by hand is held to what parse_ros_map_yaml checks.
  if (metadata.mode != "trinary" && metadata.mode != "scale" && metadata.mode != "raw") {
    fail(source, "unknown mode \"" + metadata.mode + "\" (map_server knows trinary, scale, raw)");
  }
  if (!(metadata.free_thresh >= 0 && metadata.occupied_thresh <= 1 &&
        metadata.free_thresh <= metadata.occupied_thresh) ||
      (metadata.mode == "scale" && !(metadata.free_thresh < metadata.occupied_thresh))) {
    fail(source, "thresholds free " + std::to_string(metadata.free_thresh) + ", occupied " +
                     std::to_string(metadata.occupied_thresh) +
                     ": need 0 <= free <= occupied <= 1, free < occupied in scale mode");
  }
  const PgmImage image = parse_pgm(pgm, source);
  map.width = image.width;
  map.height = image.height;

  // One lookup table per pixel value, as map_server's modes read a pixel (map_io.hpp).
  const double max = static_cast<double>(image.maxval);
  const double occupied = metadata.occupied_thresh;
  const double free = metadata.free_thresh;
  std::array<std::int8_t, 256> table{};
  for (std::uint32_t v = 0; v <= image.maxval; ++v) {
    const double shade = static_cast<double>(v);
    if (metadata.mode == "raw") {
      const double level = std::round(255.0 * shade / max);  // exactly v when maxval is 255
      table[v] = level <= 100 ? static_cast<std::int8_t>(level) : std::int8_t{-1};
      continue;
    }
    const double p = metadata.negate ? shade / max : (max - shade) / max;
    if (p > occupied) {
      table[v] = 100;
    } else if (p < free) {
      table[v] = 0;
    } else if (metadata.mode == "scale") {
      // free ≤ p ≤ occupied and free < occupied (parse_ros_map_yaml): the ratio is in 0..1.
      table[v] = static_cast<std::int8_t>(std::rint((p - free) / (occupied - free) * 100.0));
    } else {
      table[v] = -1;
    }
  }
  map.values.resize(image.pixels.size());
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const auto v = static_cast<unsigned char>(image.pixels[i]);
    if (v > image.maxval) {
      fail(source, "pixel " + std::to_string(i) + " has value " + std::to_string(v) +
                       " above maxval " + std::to_string(image.maxval));
    }
    map.values[i] = table[v];
  }
  return map;
}

RosOccupancy read_ros_occupancy(const RosMapMetadata& metadata) {
  return parse_ros_occupancy(metadata, read_file(metadata.image));
}

RosOccupancy read_ros_occupancy(const std::filesystem::path& yaml_file) {
  const RosMapMetadata metadata = parse_ros_map_yaml(read_file(yaml_file), yaml_file);
  std::error_code ec;
  if (!fs::is_regular_file(metadata.image, ec)) {
    fail(yaml_file.string(), "image '" + metadata.image.string() + "' not found");
  }
  return read_ros_occupancy(metadata);
}

namespace {

RosMap ros_map_of(RosOccupancy occupancy, const OccupancyOptions& options) {
  RosMap map;
  map.grid = grid_from_occupancy(occupancy.values, occupancy.width, occupancy.height, options);
  map.metadata = std::move(occupancy.metadata);
  map.occupancy = std::move(occupancy.values);
  return map;
}

}  // namespace

RosMap parse_ros_map(const RosMapMetadata& metadata, std::string_view pgm,
                     const OccupancyOptions& options) {
  return ros_map_of(parse_ros_occupancy(metadata, pgm), options);
}

RosMap read_ros_map(const std::filesystem::path& yaml_file, const OccupancyOptions& options) {
  return ros_map_of(read_ros_occupancy(yaml_file), options);
}

// ---- Dispatch ----------------------------------------------------------------------------------

Grid read_grid(const std::filesystem::path& file, const OccupancyOptions& options) {
  std::string ext = file.extension().string();
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  if (ext == ".map") return read_movingai_map(file);
  if (ext == ".yaml" || ext == ".yml") return read_ros_map(file, options).grid;
  fail(file.string(), "unknown map format " + in_quotes(ext) +
                          "; expected a Moving AI .map or a ROS map_server .yaml");
}

}  // namespace rstar::core
