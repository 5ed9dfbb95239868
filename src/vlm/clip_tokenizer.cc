#include "vlm/clip_tokenizer.h"

#include <algorithm>
#include <climits>
#include <fstream>
#include <utility>

#include <zlib.h>

#include "core/error.h"
#include "core/files.h"
#include "io/sha256.h"

namespace lcagent::vlm {
namespace {

// Merges used by the reference: lines[1 : 49152 - 256 - 2 + 1].
constexpr int kNumMerges = 49152 - 256 - 2;

// SHA-256 of openai/CLIP's clip/bpe_simple_vocab_16e6.txt.gz: every OpenAI CLIP checkpoint was
// trained with these ids, so any other merges file would silently give the weights wrong tokens.
constexpr const char* kOpenAiMergesSha256 = "924691ac288e54409236115652ad4aa250f48203de50a9e4722a6ecd48d6804a";

std::string ReadGzip(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw Error("CLIP tokenizer: cannot open merges file '" + path + "' (supply bpe_simple_vocab_16e6.txt.gz from openai/CLIP)");
  std::string out;
  char buf[1 << 16];
  int n = 0;
  while ((n = gzread(f, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  int err = 0;
  const char* msg = gzerror(f, &err);
  const std::string why = msg ? msg : "";
  gzclose(f);
  if (n < 0 || (err != Z_OK && err != Z_STREAM_END)) {
    throw Error("CLIP tokenizer: merges file '" + path + "' is not a readable gzip file: " + why);
  }
  return out;
}

void AppendUtf8(std::string& s, char32_t c) {
  if (c < 0x80) {
    s += static_cast<char>(c);
  } else if (c < 0x800) {
    s += static_cast<char>(0xC0 | (c >> 6));
    s += static_cast<char>(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    s += static_cast<char>(0xE0 | (c >> 12));
    s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (c & 0x3F));
  } else {
    s += static_cast<char>(0xF0 | (c >> 18));
    s += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
    s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (c & 0x3F));
  }
}

std::string ToUtf8(const std::u32string& s) {
  std::string out;
  for (char32_t c : s) AppendUtf8(out, c);
  return out;
}

// Strict UTF-8 decoding; throws on malformed input (Python str input is always valid).
std::u32string FromUtf8(std::string_view s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char b = static_cast<unsigned char>(s[i]);
    int len = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : (b >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > s.size()) throw Error("CLIP tokenizer: text is not valid UTF-8 at byte " + std::to_string(i));
    char32_t c = len == 1 ? b : len == 2 ? (b & 0x1F) : len == 3 ? (b & 0x0F) : (b & 0x07);
    for (int k = 1; k < len; ++k) {
      const unsigned char n = static_cast<unsigned char>(s[i + k]);
      if ((n >> 6) != 2) throw Error("CLIP tokenizer: text is not valid UTF-8 at byte " + std::to_string(i + k));
      c = (c << 6) | (n & 0x3F);
    }
    out += c;
    i += len;
  }
  return out;
}

bool In(char32_t c, char32_t lo, char32_t hi) { return c >= lo && c <= hi; }

// Unicode White_Space (the regex module's \s).
bool IsSpace(char32_t c) {
  return In(c, 0x09, 0x0D) || c == 0x20 || c == 0x85 || c == 0xA0 || c == 0x1680 || In(c, 0x2000, 0x200A) ||
         c == 0x2028 || c == 0x2029 || c == 0x202F || c == 0x205F || c == 0x3000;
}

// str.strip() also strips the ASCII separators 0x1C-0x1F.
bool IsStripSpace(char32_t c) { return IsSpace(c) || In(c, 0x1C, 0x1F); }

// \p{N} for digits and the common numeric symbols.
bool IsNumber(char32_t c) {
  return In(c, '0', '9') || c == 0xB2 || c == 0xB3 || c == 0xB9 || In(c, 0xBC, 0xBE) || In(c, 0x660, 0x669) ||
         In(c, 0x6F0, 0x6F9) || In(c, 0x966, 0x96F) || In(c, 0xE50, 0xE59) || c == 0x2070 || In(c, 0x2074, 0x2079) ||
         In(c, 0x2080, 0x2089) || In(c, 0x2150, 0x2189) || In(c, 0x2460, 0x249B) || c == 0x3007 ||
         In(c, 0x3021, 0x3029) || In(c, 0xFF10, 0xFF19);
}

// \p{L} for Latin, Greek, Cyrillic, Armenian, Hebrew, Arabic, Devanagari, Thai, CJK, kana, Hangul.
bool IsLetter(char32_t c) {
  if (c < 0x80) return In(c, 'a', 'z') || In(c, 'A', 'Z');
  return c == 0xAA || c == 0xB5 || c == 0xBA || In(c, 0xC0, 0xD6) || In(c, 0xD8, 0xF6) || In(c, 0xF8, 0x2C1) ||
         In(c, 0x2C6, 0x2D1) || In(c, 0x2E0, 0x2E4) || c == 0x2EC || c == 0x2EE || In(c, 0x370, 0x374) ||
         In(c, 0x376, 0x377) || In(c, 0x37A, 0x37D) || c == 0x37F || c == 0x386 || In(c, 0x388, 0x38A) || c == 0x38C ||
         In(c, 0x38E, 0x3A1) || In(c, 0x3A3, 0x3F5) || In(c, 0x3F7, 0x481) || In(c, 0x48A, 0x52F) ||
         In(c, 0x531, 0x556) || In(c, 0x561, 0x587) || In(c, 0x5D0, 0x5EA) || In(c, 0x620, 0x64A) ||
         In(c, 0x671, 0x6D3) || In(c, 0x904, 0x939) || In(c, 0xE01, 0xE30) || In(c, 0x1100, 0x11FF) ||
         In(c, 0x1E00, 0x1FBC) || In(c, 0x3041, 0x3096) || In(c, 0x30A1, 0x30FA) || In(c, 0x3400, 0x4DBF) ||
         In(c, 0x4E00, 0x9FFF) || In(c, 0xAC00, 0xD7A3) || In(c, 0xF900, 0xFAFF) || In(c, 0xFF21, 0xFF3A) ||
         In(c, 0xFF41, 0xFF5A) || In(c, 0x20000, 0x2FFFF);
}

// str.lower() for ASCII, Latin-1, Latin Extended-A, Greek and Cyrillic capitals.
std::u32string Lower(const std::u32string& s) {
  std::u32string out;
  for (char32_t c : s) {
    if (In(c, 'A', 'Z') || (In(c, 0xC0, 0xDE) && c != 0xD7) || In(c, 0x391, 0x3AB) || In(c, 0x410, 0x42F)) {
      c += 0x20;
    } else if (In(c, 0x400, 0x40F)) {
      c += 0x50;
    } else if (c == 0x130) {
      out += U'i';
      c = 0x307;  // Python lowers 'İ' to "i\u0307"
    } else if (c == 0x178) {
      c = 0xFF;
    } else if ((In(c, 0x100, 0x12F) || In(c, 0x132, 0x137) || In(c, 0x14A, 0x177)) && c % 2 == 0) {
      c += 1;
    } else if ((In(c, 0x139, 0x148) || In(c, 0x179, 0x17E)) && c % 2 == 1) {
      c += 1;
    }
    out += c;
  }
  return out;
}

struct Entity {
  const char* name;
  char32_t code;
  bool needs_semicolon;
};

// The named references html.unescape resolves that plausibly occur in instructions.
constexpr Entity kEntities[] = {
    {"amp", '&', false},     {"lt", '<', false},       {"gt", '>', false},      {"quot", '"', false},
    {"apos", '\'', true},    {"nbsp", 0xA0, false},    {"copy", 0xA9, false},   {"reg", 0xAE, false},
    {"deg", 0xB0, false},    {"times", 0xD7, false},   {"divide", 0xF7, false}, {"middot", 0xB7, false},
    {"laquo", 0xAB, false},  {"raquo", 0xBB, false},   {"sect", 0xA7, false},   {"pound", 0xA3, false},
    {"yen", 0xA5, false},    {"cent", 0xA2, false},    {"euro", 0x20AC, true},  {"hellip", 0x2026, true},
    {"mdash", 0x2014, true}, {"ndash", 0x2013, true},  {"lsquo", 0x2018, true}, {"rsquo", 0x2019, true},
    {"ldquo", 0x201C, true}, {"rdquo", 0x201D, true},  {"bull", 0x2022, true},  {"trade", 0x2122, true},
};

bool IsHex(char32_t c) { return In(c, '0', '9') || In(c, 'a', 'f') || In(c, 'A', 'F'); }

// One pass of html.unescape (numeric references and the named ones above).
std::u32string HtmlUnescape(const std::u32string& s) {
  std::u32string out;
  for (std::size_t i = 0; i < s.size();) {
    if (s[i] != '&') {
      out += s[i++];
      continue;
    }
    std::size_t j = i + 1;
    if (j < s.size() && s[j] == '#') {
      ++j;
      const bool hex = j < s.size() && (s[j] == 'x' || s[j] == 'X');
      if (hex) ++j;
      const std::size_t start = j;
      unsigned long long v = 0;
      while (j < s.size() && (hex ? IsHex(s[j]) : In(s[j], '0', '9'))) {
        const char32_t d = s[j];
        const unsigned digit = In(d, '0', '9') ? d - '0' : In(d, 'a', 'f') ? d - 'a' + 10 : d - 'A' + 10;
        if (v < 0x110000) v = v * (hex ? 16 : 10) + digit;
        ++j;
      }
      if (j > start) {
        if (j < s.size() && s[j] == ';') ++j;
        const bool invalid = v == 0 || v >= 0x110000 || In(static_cast<char32_t>(v), 0xD800, 0xDFFF);
        out += invalid ? char32_t{0xFFFD} : static_cast<char32_t>(v);
        i = j;
        continue;
      }
      out += s[i++];
      continue;
    }
    bool matched = false;
    for (const Entity& e : kEntities) {
      const std::size_t n = std::char_traits<char>::length(e.name);
      if (i + 1 + n > s.size()) continue;
      bool same = true;
      for (std::size_t k = 0; k < n && same; ++k) same = s[i + 1 + k] == static_cast<char32_t>(e.name[k]);
      if (!same) continue;
      const bool semi = i + 1 + n < s.size() && s[i + 1 + n] == ';';
      if (!semi && e.needs_semicolon) continue;
      out += e.code;
      i += 1 + n + (semi ? 1 : 0);
      matched = true;
      break;
    }
    if (!matched) out += s[i++];
  }
  return out;
}

// Python's strip, then re.sub(r'\s+', ' ', ...) and strip again.
std::u32string CleanWhitespace(const std::u32string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && IsStripSpace(s[b])) ++b;
  while (e > b && IsStripSpace(s[e - 1])) --e;
  std::u32string out;
  bool space = false;
  for (std::size_t i = b; i < e; ++i) {
    if (IsSpace(s[i])) {
      space = true;
      continue;
    }
    if (space && !out.empty()) out += U' ';
    space = false;
    out += s[i];
  }
  return out;
}

bool StartsWith(const std::u32string& s, std::size_t i, std::u32string_view p) {
  return s.compare(i, p.size(), p) == 0;
}

// re.findall of the reference pattern: at each position, the first alternative that matches.
std::vector<std::u32string> SplitPattern(const std::u32string& s) {
  static const std::u32string_view kFixed[] = {U"<|startoftext|>", U"<|endoftext|>", U"'s", U"'t", U"'re",
                                               U"'ve", U"'m", U"'ll", U"'d"};
  std::vector<std::u32string> out;
  for (std::size_t i = 0; i < s.size();) {
    bool fixed = false;
    for (std::u32string_view p : kFixed) {
      if (StartsWith(s, i, p)) {
        out.emplace_back(p);
        i += p.size();
        fixed = true;
        break;
      }
    }
    if (fixed) continue;
    std::size_t j = i;
    if (IsLetter(s[i])) {
      while (j < s.size() && IsLetter(s[j])) ++j;
    } else if (IsNumber(s[i])) {
      j = i + 1;
    } else if (!IsSpace(s[i])) {
      while (j < s.size() && !IsSpace(s[j]) && !IsLetter(s[j]) && !IsNumber(s[j])) ++j;
    } else {
      ++i;  // whitespace matches no alternative
      continue;
    }
    out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace

ClipTokenizer ClipTokenizer::Load(const std::string& merges_gz_path) {
  const std::string text = ReadGzip(merges_gz_path);
  ClipTokenizer t;
  t.path_ = merges_gz_path;
  // bytes_to_unicode(): printable bytes keep their code point, the rest map to 256 + n.
  std::vector<int> bs;
  for (int b = '!'; b <= '~'; ++b) bs.push_back(b);
  for (int b = 0xA1; b <= 0xAC; ++b) bs.push_back(b);
  for (int b = 0xAE; b <= 0xFF; ++b) bs.push_back(b);
  std::vector<char32_t> cs(bs.begin(), bs.end());
  int extra = 0;
  for (int b = 0; b < 256; ++b) {
    if (std::find(bs.begin(), bs.end(), b) == bs.end()) {
      bs.push_back(b);
      cs.push_back(static_cast<char32_t>(256 + extra++));
    }
  }
  t.byte_encoder_.assign(256, "");
  for (std::size_t i = 0; i < bs.size(); ++i) {
    std::string sym;
    AppendUtf8(sym, cs[i]);
    t.byte_encoder_[bs[i]] = sym;
    t.byte_decoder_[sym] = bs[i];
    t.vocab_.push_back(sym);
  }
  for (std::size_t i = 0; i < bs.size(); ++i) t.vocab_.push_back(t.byte_encoder_[bs[i]] + "</w>");

  std::size_t pos = text.find('\n');  // line 0 is the version header
  int rank = 0;
  while (rank < kNumMerges && pos != std::string::npos && pos + 1 < text.size()) {
    const std::size_t next = text.find('\n', pos + 1);
    const std::string line = text.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
    pos = next;
    const std::size_t sp = line.find(' ');
    if (sp == std::string::npos || sp == 0 || sp + 1 >= line.size() || line.find(' ', sp + 1) != std::string::npos) {
      throw Error("CLIP tokenizer: merges file '" + merges_gz_path + "' line " + std::to_string(rank + 2) +
                  " is not a pair \"a b\": '" + line + "'");
    }
    t.ranks_.emplace(line, rank++);
    t.vocab_.push_back(line.substr(0, sp) + line.substr(sp + 1));
  }
  if (rank != kNumMerges) {
    throw Error("CLIP tokenizer: merges file '" + merges_gz_path + "' has " + std::to_string(rank) + " merges, " +
                std::to_string(kNumMerges) + " needed (not bpe_simple_vocab_16e6.txt.gz?)");
  }
  if (const std::string sum = Sha256File(merges_gz_path); sum != kOpenAiMergesSha256) {
    throw Error("CLIP tokenizer: merges file '" + merges_gz_path + "' has SHA-256 " + sum +
                ", not that of openai/CLIP's bpe_simple_vocab_16e6.txt.gz (" + kOpenAiMergesSha256 +
                "): its token ids would not match CLIP weights; supply the original file");
  }
  t.vocab_.push_back("<|startoftext|>");
  t.vocab_.push_back("<|endoftext|>");
  for (std::size_t i = 0; i < t.vocab_.size(); ++i) t.encoder_[t.vocab_[i]] = static_cast<std::int64_t>(i);
  t.sot_ = t.encoder_.at("<|startoftext|>");
  t.eot_ = t.encoder_.at("<|endoftext|>");
  return t;
}

std::vector<std::string> ClipTokenizer::Bpe(const std::string& word) const {
  // Split into alphabet symbols (each is one UTF-8 code point).
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < word.size();) {
    const unsigned char b = static_cast<unsigned char>(word[i]);
    const std::size_t len = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : 4;
    parts.push_back(word.substr(i, len));
    i += len;
  }
  if (parts.empty()) return parts;
  parts.back() += "</w>";
  while (parts.size() > 1) {
    int best = INT_MAX;
    std::size_t at = 0;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      auto it = ranks_.find(parts[i] + " " + parts[i + 1]);
      if (it != ranks_.end() && it->second < best) best = it->second, at = i;
    }
    if (best == INT_MAX) break;
    const std::string first = parts[at], second = parts[at + 1];
    // Merge every occurrence of the pair, left to right, as the reference does.
    std::vector<std::string> merged;
    for (std::size_t i = 0; i < parts.size();) {
      if (i + 1 < parts.size() && parts[i] == first && parts[i + 1] == second) {
        merged.push_back(first + second);
        i += 2;
      } else {
        merged.push_back(parts[i++]);
      }
    }
    parts = std::move(merged);
  }
  return parts;
}

std::vector<std::string> ClipTokenizer::BpeTokens(std::string_view text) const {
  std::u32string s = FromUtf8(text);
  s = HtmlUnescape(HtmlUnescape(s));
  s = Lower(CleanWhitespace(s));
  std::vector<std::string> out;
  for (const std::u32string& piece : SplitPattern(s)) {
    const std::string utf8 = ToUtf8(piece);
    if (utf8 == "<|startoftext|>" || utf8 == "<|endoftext|>") {
      out.push_back(utf8);
      continue;
    }
    std::string mapped;
    for (unsigned char b : utf8) mapped += byte_encoder_[b];
    for (std::string& tok : Bpe(mapped)) out.push_back(std::move(tok));
  }
  return out;
}

std::vector<std::int64_t> ClipTokenizer::Encode(std::string_view text) const {
  std::vector<std::int64_t> ids = {sot_};
  for (const std::string& tok : BpeTokens(text)) {
    auto it = encoder_.find(tok);
    if (it == encoder_.end()) throw Error("CLIP tokenizer: BPE token '" + tok + "' is not in the vocabulary of '" + path_ + "'");
    ids.push_back(it->second);
  }
  ids.push_back(eot_);
  return ids;
}

std::string ClipTokenizer::Decode(const std::vector<std::int64_t>& ids) const {
  std::string joined;
  for (std::int64_t id : ids) {
    if (id < 0 || id >= VocabSize()) throw Error("CLIP tokenizer: id " + std::to_string(id) + " out of range");
    joined += vocab_[static_cast<std::size_t>(id)];
  }
  std::string bytes;
  for (std::size_t i = 0; i < joined.size();) {
    const unsigned char b = static_cast<unsigned char>(joined[i]);
    const std::size_t len = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : 4;
    auto it = byte_decoder_.find(joined.substr(i, len));
    if (it != byte_decoder_.end()) bytes += static_cast<char>(it->second);
    i += len;
  }
  std::string out;
  for (std::size_t i = 0; i < bytes.size();) {
    if (bytes.compare(i, 4, "</w>") == 0) {
      out += ' ';
      i += 4;
    } else {
      out += bytes[i++];
    }
  }
  return out;
}

void ClipTokenizer::Save(const std::string& dir) const {
  const std::string dest = dir + "/" + FileName();
  try {
    WriteTextFile(dest, ReadTextFile(path_));
  } catch (const Error& e) {
    throw Error(std::string("CLIP tokenizer: cannot copy its merges file: ") + e.what());
  }
}

}  // namespace lcagent::vlm
