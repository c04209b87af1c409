#include "sblimp/report/json.h"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sblimp/report/report.h"

namespace sblimp::report {
namespace {

class JsonParser {
 public:
  explicit JsonParser(const std::string& s) : s_(s) {}
  Json ParseDocument() {
    Json v = Value(0);
    Space();
    if (i_ != s_.size()) Fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw ReportError("JSON: " + what + " at offset " + std::to_string(i_));
  }
  void Space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  bool Eat(char c) {
    Space();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void Expect(char c) {
    if (!Eat(c)) Fail(std::string("expected '") + c + "'");
  }
  std::string String() {
    Expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        if (i_ >= s_.size()) Fail("bad escape");
        c = s_[i_++];
        switch (c) {
          case 'n': out += '\n'; break;
          case 't': out += '\t'; break;
          case 'r': out += '\r'; break;
          case 'b': out += '\b'; break;
          case 'f': out += '\f'; break;
          case 'u':  // kept as written: the summary has no such text
            out += "\\u";
            break;
          default: out += c;
        }
      } else {
        out += c;
      }
    }
    if (i_ >= s_.size()) Fail("unterminated string");
    ++i_;
    return out;
  }
  Json Value(int depth) {
    if (depth > 32) Fail("nested too deep");
    Space();
    if (i_ >= s_.size()) Fail("unexpected end");
    Json v;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      v.kind = Json::Kind::kObject;
      if (Eat('}')) return v;
      do {
        Space();
        std::string key = String();
        Expect(':');
        v.members[key] = Value(depth + 1);
      } while (Eat(','));
      Expect('}');
    } else if (c == '[') {
      ++i_;
      v.kind = Json::Kind::kArray;
      if (Eat(']')) return v;
      do v.items.push_back(Value(depth + 1));
      while (Eat(','));
      Expect(']');
    } else if (c == '"') {
      v.kind = Json::Kind::kString;
      v.text = String();
    } else if (s_.compare(i_, 4, "true") == 0 || s_.compare(i_, 5, "false") == 0) {
      v.kind = Json::Kind::kBool;
      v.boolean = s_[i_] == 't';
      i_ += v.boolean ? 4 : 5;
    } else if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
    } else {
      const std::size_t start = i_;
      while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' ||
                                s_[i_] == '+' || s_[i_] == '.' || s_[i_] == 'e' || s_[i_] == 'E'))
        ++i_;
      if (i_ == start) Fail("unexpected character");
      v.kind = Json::Kind::kNumber;
      v.text = s_.substr(start, i_ - start);
    }
    return v;
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

}  // namespace

Json ParseJson(const std::string& text) { return JsonParser(text).ParseDocument(); }

// A whole file parsed as one JSON object; ReportError names the file.
Json ReadJsonObject(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReportError("cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  Json doc;
  try {
    doc = ParseJson(s);
  } catch (const ReportError& e) {
    throw ReportError(path + ": " + e.what());
  }
  if (doc.kind != Json::Kind::kObject) throw ReportError(path + ": not a JSON object");
  return doc;
}

void ReadNumber(const Json& o, const char* key, double& out) {
  const Json* v = o.Get(key);
  if (v != nullptr && v->kind == Json::Kind::kNumber) out = std::strtod(v->text.c_str(), nullptr);
}
void ReadNumber(const Json& o, const char* key, std::int64_t& out) {
  const Json* v = o.Get(key);
  if (v != nullptr && v->kind == Json::Kind::kNumber) out = std::strtoll(v->text.c_str(), nullptr, 10);
}
void ReadNumber(const Json& o, const char* key, std::uint64_t& out) {
  const Json* v = o.Get(key);
  if (v != nullptr && v->kind == Json::Kind::kNumber) out = std::strtoull(v->text.c_str(), nullptr, 10);
}
void ReadString(const Json& o, const char* key, std::string& out) {
  const Json* v = o.Get(key);
  if (v != nullptr && v->kind == Json::Kind::kString) out = v->text;
}
void ReadBool(const Json& o, const char* key, bool& out) {
  const Json* v = o.Get(key);
  if (v != nullptr && v->kind == Json::Kind::kBool) out = v->boolean;
}

}  // namespace sblimp::report
