#include "config/yaml_document.h"

#include <yaml-cpp/anchor.h>
#include <yaml-cpp/eventhandler.h>

#include <sstream>
#include <vector>

namespace mdqn::config {

namespace {
// Records where each document starts; the content is read separately with YAML::Load.
struct DocumentStarts : YAML::EventHandler {
  std::vector<YAML::Mark> marks;
  void OnDocumentStart(const YAML::Mark& mark) override { marks.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

int line_of(const YAML::Mark& m) { return m.line >= 0 ? m.line + 1 : 0; }
}  // namespace

YamlDocumentResult load_single_yaml_document(const std::string& text) {
  YamlDocumentResult r;
  try {
    std::stringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts starts;
    // Three document starts are enough to know the answer (a stuck parser may first report one
    // real document); a document that starts where the previous one did means the parser is stuck
    // on a token it does not consume.
    while (starts.marks.size() < 3 && parser.HandleNextDocument(starts)) {
      const auto& m = starts.marks;
      if (m.size() >= 2 && m[m.size() - 1].pos == m[m.size() - 2].pos) {
        r.problem = "invalid YAML: unexpected token at the start of a document (a stray ',' ?)";
        r.line = line_of(m.back());
        return r;
      }
    }
    if (starts.marks.size() > 1) {
      r.problem = "more than one YAML document (---): a config is one document";
      r.line = line_of(starts.marks[1]);
      return r;
    }
    if (!starts.marks.empty()) r.root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.problem = "invalid YAML: " + e.msg;
    r.line = line_of(e.mark);
  }
  return r;
}

}  // namespace mdqn::config
