// Tests of the R6B reader and writer: known values, tokenisation, plain == gzip, every malformed-line
// kind (file + line in the ParseError), skip mode, truncated gzip, fixed vocabulary, batching.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "lga/errors.hpp"
#include "lga/recommend/r6b_reader.hpp"
#include "lga/recommend/r6b_writer.hpp"

namespace {

std::string temp_path(const std::string& name) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/lga_r6b_test_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir + "/" + name;
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = temp_path(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string write_gz(const std::string& name, const std::string& text) {
  const std::string p = temp_path(name);
  gzFile g = gzopen(p.c_str(), "wb");
  gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
  gzclose(g);
  return p;
}

std::string read_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

lga::R6BBatch read_all(const std::vector<std::string>& paths, lga::R6BReaderOptions o = {}) {
  lga::R6BReader r(paths, o);
  lga::R6BBatch all, b;
  all.clear();
  while (r.next(b)) {
    const auto f0 = all.feature_indices.size();
    const auto p0 = all.pool_indices.size();
    for (std::size_t t = 0; t < b.size(); ++t) {
      all.timestamp.push_back(b.timestamp[t]);
      all.displayed.push_back(b.displayed[t]);
      all.click.push_back(b.click[t]);
      all.feature_indptr.push_back(static_cast<std::int32_t>(f0) + b.feature_indptr[t + 1]);
      all.pool_indptr.push_back(static_cast<std::int64_t>(p0) + b.pool_indptr[t + 1]);
      all.line.push_back(b.line[t]);
      all.file_index.push_back(b.file_index[t]);
    }
    all.feature_indices.insert(all.feature_indices.end(), b.feature_indices.begin(), b.feature_indices.end());
    all.pool_indices.insert(all.pool_indices.end(), b.pool_indices.begin(), b.pool_indices.end());
  }
  return all;
}

// Every array of two batches is equal: the same events, whatever the batching or compression.
void expect_same_events(const lga::R6BBatch& a, const lga::R6BBatch& b) {
  EXPECT_EQ(a.timestamp, b.timestamp);
  EXPECT_EQ(a.displayed, b.displayed);
  EXPECT_EQ(a.click, b.click);
  EXPECT_EQ(a.feature_indptr, b.feature_indptr);
  EXPECT_EQ(a.feature_indices, b.feature_indices);
  EXPECT_EQ(a.pool_indptr, b.pool_indptr);
  EXPECT_EQ(a.pool_indices, b.pool_indices);
  EXPECT_EQ(a.line, b.line);
}

const char* kGood =
    "1317513291 id-560620 0 |user 1 9 11 13 |id-552077 |id-560620 |id-555224\n"
    "1317513292  id-552077\t1 |user  1\t\t136 |id-552077   |id-560620\r\n"
    "1317513293 id-555224 0 |user 1 |id-552077 |id-555224\n";

TEST(R6BReader, KnownValuesAndWhitespaceRuns) {
  const auto p = write_text("good.txt", kGood);
  const auto b = read_all({p});
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.timestamp, (std::vector<std::int64_t>{1317513291, 1317513292, 1317513293}));
  // indices by first appearance: id-560620 (displayed, line 1), id-552077, id-555224
  EXPECT_EQ(b.displayed, (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(b.click, (std::vector<std::uint8_t>{0, 1, 0}));
  EXPECT_EQ(b.feature_indptr, (std::vector<std::int32_t>{0, 4, 6, 7}));
  EXPECT_EQ(b.feature_indices, (std::vector<std::int32_t>{0, 8, 10, 12, 0, 135, 0}));  // id k -> column k-1
  EXPECT_EQ(b.pool_indptr, (std::vector<std::int64_t>{0, 3, 5, 7}));
  EXPECT_EQ(b.pool_indices, (std::vector<std::int32_t>{1, 0, 2, 1, 0, 1, 2}));
  EXPECT_EQ(b.line, (std::vector<std::int64_t>{1, 2, 3}));
  lga::R6BReader r({p});
  lga::R6BBatch tmp;
  while (r.next(tmp)) {
  }
  EXPECT_EQ(r.article_names(), (std::vector<std::string>{"id-560620", "id-552077", "id-555224"}));
  EXPECT_EQ(r.article_numbers(), (std::vector<std::int64_t>{560620, 552077, 555224}));
  EXPECT_EQ(r.article_index("id-555224"), 2);
  EXPECT_EQ(r.article_index("id-1"), -1);
  EXPECT_EQ(r.lines_read(), 3u);
  EXPECT_EQ(r.events_read(), 3u);
}

TEST(R6BReader, ArticleIdsKeepLeadingZeros) {
  std::int64_t a = 0, b = 0;
  const std::string s1 = "id-012", s2 = "id-12";
  ASSERT_TRUE(lga::parse_article_id(s1.data(), s1.data() + s1.size(), &a));
  ASSERT_TRUE(lga::parse_article_id(s2.data(), s2.data() + s2.size(), &b));
  EXPECT_NE(a, b);
  EXPECT_EQ(lga::article_name(a), "id-012");
  EXPECT_EQ(lga::article_number(a), 12);
}

TEST(R6BReader, PlainEqualsGzipAndBatchSizesAgree) {
  std::string text;
  for (int i = 0; i < 3000; ++i)
    text += std::to_string(1317513291 + i) + " id-55" + std::to_string(1000 + i % 7) + " " +
            std::to_string(i % 3 == 0) + " |user 1 " + std::to_string(2 + i % 100) +
            " |id-551000 |id-551001 |id-551002 |id-551003 |id-551004 |id-551005 |id-551006\n";
  const auto plain = write_text("many.txt", text);
  const auto gz = write_gz("many.txt.gz", text);
  lga::R6BReaderOptions small;
  small.batch_size = 7;
  small.buffer_bytes = 4096;  // forces many refills and lines across buffer boundaries
  small.max_line_bytes = 256;
  const auto a = read_all({plain});
  const auto b = read_all({gz}, small);
  ASSERT_EQ(a.size(), 3000u);
  expect_same_events(a, b);
}

// One batch past the reader's sizing probe (2^17 events: the batch is then reserved for the events the
// file's remaining bytes predict) holds exactly what small batches hold, whether the estimate is short
// (plain: the lines grow longer after the probe) or long (gzip of repetitive text).
TEST(R6BReader, OneLargeBatchPastTheSizingProbeEqualsSmallBatches) {
  std::string text;
  const int n = (1 << 17) + 20000;
  for (int i = 0; i < n; ++i) {
    text += std::to_string(1317513291 + i) + " id-55100" + std::to_string(i % 5) + " " + std::to_string(i % 4 == 0) +
            " |user 1 " + std::to_string(2 + i % 90);
    if (i >= (1 << 17)) text += " 95 96 97 98 99 100 101 102";  // longer lines than the probe's
    text += " |id-551000 |id-551001 |id-551002 |id-551003 |id-551004";
    if (i >= (1 << 17)) text += " |id-551005 |id-551006 |id-551007 |id-551008";
    text += "\n";
  }
  for (const auto& p : {write_text("probe.txt", text), write_gz("probe.txt.gz", text)}) {
    lga::R6BReaderOptions one, small;
    one.batch_size = std::size_t(1) << 40;
    small.batch_size = 4096;
    lga::R6BReader r({p}, one);
    lga::R6BBatch a;
    ASSERT_TRUE(r.next(a));
    const auto b = read_all({p}, small);
    ASSERT_EQ(a.size(), static_cast<std::size_t>(n));
    expect_same_events(a, b);
    EXPECT_FALSE(r.next(a));
  }
}

TEST(R6BReader, ConcatenatedGzipMembersAndSeveralFiles) {
  const std::string l1 = "1 id-1 0 |user 1 |id-1\n", l2 = "2 id-2 1 |user 1 2 |id-1 |id-2\n";
  const auto g1 = write_gz("m1.gz", l1), g2 = write_gz("m2.gz", l2);
  const auto cat = temp_path("members.gz");
  std::ofstream(cat, std::ios::binary) << read_bytes(g1) << read_bytes(g2);
  const auto b = read_all({cat, g2});
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.timestamp, (std::vector<std::int64_t>{1, 2, 2}));
  EXPECT_EQ(b.line, (std::vector<std::int64_t>{1, 2, 1}));  // line numbers restart per file
  EXPECT_EQ(b.file_index, (std::vector<std::int32_t>{0, 0, 1}));
}

TEST(R6BReader, LastLineWithoutNewlineAndEmptyFile) {
  const auto p = write_text("nonl.txt", "5 id-9 1 |user 1 |id-9");
  const auto b = read_all({p});
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b.click[0], 1);
  const auto e = write_text("empty.txt", "");
  EXPECT_EQ(read_all({e}).size(), 0u);
}

struct Bad {
  std::string line;
  std::string what;
};

TEST(R6BReader, EachMalformedKindRaisesParseErrorWithFileAndLine) {
  const std::vector<Bad> bad = {
      {"", "empty line"},
      {"1317513291", "wrong field count"},
      {"1317513291 id-1", "wrong field count"},
      {"1317513291 id-1 0", "wrong field count"},
      {"1317513291 id-1 0 |user 1 2", "wrong field count: no pool"},
      {"13175x3291 id-1 0 |user 1 |id-1", "timestamp '13175x3291'"},
      {"-5 id-1 0 |user 1 |id-1", "timestamp '-5'"},
      {"1317513291 id-x1 0 |user 1 |id-1", "displayed article 'id-x1'"},
      {"1317513291 560620 0 |user 1 |id-1", "displayed article '560620'"},
      {"1317513291 id-1 2 |user 1 |id-1", "click '2' is not 0 or 1"},
      {"1317513291 id-1 01 |user 1 |id-1", "click '01'"},
      {"1317513291 id-1 0 user 1 |id-1", "expected '|user'"},
      {"1317513291 id-1 0 |user 1 x |id-1", "feature id 'x' is not an integer"},
      {"1317513291 id-1 0 |user 1 137 |id-1", "feature id 137 outside 1..136"},
      {"1317513291 id-1 0 |user 0 |id-1", "feature id 0 outside 1..136"},
      {"1317513291 id-1 0 |user 1 5 5 |id-1", "feature id 5 repeated"},
      {"1317513291 id-1 0 |user 1 |id-1 |foo", "unknown token '|foo'"},
      {"1317513291 id-1 0 |user 1 |id-1 id-2", "unknown token 'id-2'"},
      {"1317513291 id-1 0 |user 1 |id-2 |id-3", "displayed article id-1 is not in its pool"},
      {"1317513291 id-1 0 |user 1 |id-1 |id-1", "pool entry |id-1 repeated"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const std::string text = std::string("1 id-1 0 |user 1 |id-1\n2 id-1 1 |user 1 |id-1\n") + bad[i].line + "\n";
    const auto p = write_text("bad" + std::to_string(i) + ".txt", text);
    lga::R6BReader r({p});
    lga::R6BBatch b;
    try {
      while (r.next(b)) {
      }
      ADD_FAILURE() << "no ParseError for '" << bad[i].line << "'";
    } catch (const lga::ParseError& e) {
      EXPECT_EQ(e.file(), p);
      EXPECT_EQ(e.line(), 3) << bad[i].line;
      EXPECT_NE(std::string(e.what()).find(bad[i].what), std::string::npos)
          << e.what() << " / expected " << bad[i].what;
      EXPECT_NE(std::string(e.what()).find(p + ":3:"), std::string::npos) << e.what();
    }
    EXPECT_THROW(r.next(b), lga::ParseError);  // the reader stays failed
  }
}

TEST(R6BReader, SkipModeCountsAndReportsFirstLines) {
  std::string text;
  std::vector<long long> bad_lines;
  for (int i = 1; i <= 40; ++i) {
    if (i % 3 == 0) {
      text += std::to_string(i) + " id-1 7 |user 1 |id-1\n";  // click not 0/1
      bad_lines.push_back(i);
    } else {
      text += std::to_string(i) + " id-1 0 |user 1 |id-1\n";
    }
  }
  const auto p = write_text("skip.txt", text);
  lga::R6BReaderOptions o;
  o.skip_malformed = true;
  o.batch_size = 5;
  lga::R6BReader r({p}, o);
  lga::R6BBatch b;
  std::vector<std::int64_t> lines;
  while (r.next(b)) lines.insert(lines.end(), b.line.begin(), b.line.end());
  EXPECT_EQ(r.malformed_count(), bad_lines.size());
  ASSERT_EQ(r.malformed_lines().size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(r.malformed_lines()[i].line, bad_lines[i]);
    EXPECT_EQ(r.malformed_lines()[i].file, p);
  }
  EXPECT_EQ(lines.size(), 40u - bad_lines.size());
  EXPECT_EQ(r.events_read() + r.malformed_count(), r.lines_read());
  for (auto l : lines) EXPECT_NE(l % 3, 0);
}

TEST(R6BReader, TruncatedGzipRaisesAndSkipModeCountsIt) {
  std::string text;
  for (int i = 0; i < 20000; ++i)
    text += std::to_string(i) + " id-1 0 |user 1 " + std::to_string(2 + i % 50) + " |id-1 |id-2\n";
  const auto full = write_gz("full.gz", text);
  const std::string bytes = read_bytes(full);
  const auto cut = temp_path("cut.gz");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  {
    lga::R6BReader r({cut});
    lga::R6BBatch b;
    try {
      while (r.next(b)) {
      }
      ADD_FAILURE() << "truncated gzip read without error";
    } catch (const lga::ParseError& e) {
      EXPECT_EQ(e.file(), cut);
      EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
      EXPECT_GT(e.line(), 1);
    }
  }
  lga::R6BReaderOptions o;
  o.skip_malformed = true;
  lga::R6BReader r({cut, full}, o);
  lga::R6BBatch b;
  std::size_t n = 0;
  while (r.next(b)) n += b.size();
  EXPECT_EQ(r.malformed_count(), 1u);
  EXPECT_GT(n, 20000u);  // the second file is read in full
  // corrupt (not truncated) stream
  std::string bad = bytes;
  for (std::size_t i = 20; i < 60; ++i) bad[i] = static_cast<char>(bad[i] ^ 0x5a);
  const auto corrupt = temp_path("corrupt.gz");
  std::ofstream(corrupt, std::ios::binary) << bad;
  EXPECT_THROW(read_all({corrupt}), lga::ParseError);
}

TEST(R6BReader, FixedVocabulary) {
  const auto p = write_text("vocab.txt", kGood);
  lga::R6BReaderOptions o;
  o.articles = {"id-555224", "id-552077", "id-560620", "id-999999"};
  const auto b = read_all({p}, o);
  EXPECT_EQ(b.displayed, (std::vector<std::int64_t>{2, 1, 0}));
  EXPECT_EQ(b.pool_indices, (std::vector<std::int32_t>{1, 2, 0, 1, 2, 1, 0}));
  o.articles = {"id-552077", "id-560620"};
  try {
    read_all({p}, o);
    ADD_FAILURE() << "unknown article accepted";
  } catch (const lga::ParseError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(std::string(e.what()).find("id-555224 is not in the fixed vocabulary"), std::string::npos) << e.what();
  }
  o.extend_articles = true;
  lga::R6BReader r({p}, o);
  lga::R6BBatch tmp;
  while (r.next(tmp)) {
  }
  EXPECT_EQ(r.article_names(), (std::vector<std::string>{"id-552077", "id-560620", "id-555224"}));
  o.articles = {"id-1", "nope"};
  EXPECT_THROW(lga::R6BReader({p}, o), std::invalid_argument);
  o.articles = {"id-1", "id-1"};
  EXPECT_THROW(lga::R6BReader({p}, o), std::invalid_argument);
}

TEST(R6BReader, OverlongLineIsMalformed) {
  std::string text = "1 id-1 0 |user 1 |id-1\n2 id-1 0 |user 1";
  for (int i = 0; i < 300; ++i) text += " |id-" + std::to_string(1000 + i);
  text += "\n3 id-1 0 |user 1 |id-1\n";
  const auto p = write_text("long.txt", text);
  lga::R6BReaderOptions o;
  o.max_line_bytes = 256;
  o.buffer_bytes = 4096;
  o.skip_malformed = true;
  lga::R6BReader r({p}, o);
  lga::R6BBatch b;
  std::vector<std::int64_t> lines;
  while (r.next(b)) lines.insert(lines.end(), b.line.begin(), b.line.end());
  EXPECT_EQ(lines, (std::vector<std::int64_t>{1, 3}));
  ASSERT_EQ(r.malformed_count(), 1u);
  EXPECT_EQ(r.malformed_lines()[0].line, 2);
}

TEST(R6BReader, BadArgumentsAndMissingFiles) {
  EXPECT_THROW(lga::R6BReader({temp_path("does_not_exist.txt")}), std::invalid_argument);
  lga::R6BReaderOptions o;
  o.batch_size = 0;
  EXPECT_THROW(lga::R6BReader({}, o), std::invalid_argument);
}

TEST(R6BWriter, RoundTripPlainAndGzip) {
  // 3 events; article indices into names; feature columns 0..135.
  const std::vector<std::string> names = {"id-552077", "id-560620", "id-555224"};
  const std::vector<std::int64_t> ts = {1317513291, 1317513291, 1317513300};
  const std::vector<std::int64_t> shown = {1, 0, 2};
  const std::vector<std::uint8_t> click = {0, 1, 0};
  const std::vector<std::int32_t> findptr = {0, 3, 4, 6}, find = {0, 8, 135, 0, 0, 12};
  const std::vector<std::int64_t> pindptr = {0, 2, 4, 7};
  const std::vector<std::int32_t> pind = {0, 1, 0, 1, 0, 1, 2};
  lga::R6BEventsView v;
  v.n = 3;
  v.timestamp = ts.data();
  v.displayed = shown.data();
  v.click = click.data();
  v.feature_indptr = findptr.data();
  v.feature_indices = find.data();
  v.feature_nnz = find.size();
  v.pool_indptr = pindptr.data();
  v.pool_indices = pind.data();
  v.pool_nnz = pind.size();
  for (int level : {0, 6}) {
    const auto p = temp_path("w" + std::to_string(level));
    {
      lga::R6BWriter w(p, names, level);
      w.write(v);
      w.close();
      EXPECT_EQ(w.events_written(), 3u);
    }
    if (level == 0) {
      EXPECT_EQ(read_bytes(p).substr(0, 58), "1317513291 id-560620 0 |user 1 9 136 |id-552077 |id-560620");
    }
    lga::R6BReaderOptions o;
    o.articles = names;
    const auto b = read_all({p}, o);
    EXPECT_EQ(b.timestamp, ts);
    EXPECT_EQ(b.displayed, shown);
    EXPECT_EQ(b.click, click);
    EXPECT_EQ(b.feature_indptr, findptr);
    EXPECT_EQ(b.feature_indices, find);
    EXPECT_EQ(b.pool_indptr, pindptr);
    EXPECT_EQ(b.pool_indices, pind);
  }
  // invalid views are rejected before anything is written
  lga::R6BWriter w(temp_path("wbad"), names);
  auto bad = v;
  const std::vector<std::int64_t> shown_bad = {2, 0, 2};  // 2 not in the pool {0, 1}
  bad.displayed = shown_bad.data();
  EXPECT_THROW(w.write(bad), std::invalid_argument);
  bad = v;
  const std::vector<std::int32_t> find_bad = {0, 8, 136, 0, 0, 12};
  bad.feature_indices = find_bad.data();
  EXPECT_THROW(w.write(bad), std::invalid_argument);
  bad = v;
  bad.feature_nnz = 5;
  EXPECT_THROW(w.write(bad), std::invalid_argument);
  EXPECT_EQ(w.events_written(), 0u);
  EXPECT_THROW(lga::R6BWriter(temp_path("x"), {"bad"}), std::invalid_argument);
  EXPECT_THROW(lga::R6BWriter(temp_path("x"), names, 10), std::invalid_argument);
}

}  // namespace
