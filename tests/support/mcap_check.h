// The reference reader on an MCAP file: tests/mcap/check_mcap.mjs (@mcap/core's indexed and streaming readers,
// ajv against each channel's JSON schema) run through node, and its one-object JSON report (the script's header).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace sag::test {

inline std::string shellQuote(const std::string& s) {  // '...' with embedded quotes closed and escaped
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct McapCheck {
  int exit_code = -1;       // 0 ok, 1 not ok, 2 usage
  nlohmann::json out;       // the report (discarded when it is not JSON)
  std::string text;         // stdout and stderr, for failure messages
};

// args: e.g. "--dump", "TOPIC:INDEX:OUTFILE" (the INDEX-th message of TOPIC to OUTFILE; an image's decoded data).
inline McapCheck runMcapChecker(const std::string& file, const std::vector<std::string>& args = {}) {
  const std::string err = file + ".stderr";
  std::string cmd = "node " + shellQuote(SAG_SOURCE_ROOT "/tests/mcap/check_mcap.mjs") + " " + shellQuote(file);
  for (const std::string& a : args) cmd += " " + shellQuote(a);
  cmd += " 2>" + shellQuote(err);
  McapCheck c;
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    ADD_FAILURE() << "cannot run " << cmd;
    return c;
  }
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), p)) > 0;) c.text.append(buf, n);
  const int status = pclose(p);
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.out = nlohmann::json::parse(c.text, nullptr, /*allow_exceptions=*/false);
  std::ifstream e(err);
  std::stringstream ss;
  ss << e.rdbuf();
  c.text += ss.str();
  std::error_code ec;
  std::filesystem::remove(err, ec);
  return c;
}

// The report of a file that must read back (dumps: TOPIC:INDEX:OUTFILE each); a failure says why.
inline nlohmann::json checkMcap(const std::string& path, const std::vector<std::string>& dumps = {}) {
  std::vector<std::string> args;
  for (const auto& d : dumps) args.insert(args.end(), {"--dump", d});
  const McapCheck c = runMcapChecker(path, args);
  if (c.out.is_discarded()) {
    ADD_FAILURE() << "the MCAP checker printed no JSON report (is tests/mcap/node_modules installed? "
                  << "scripts/install-deps.sh): " << c.text.substr(0, 2000);
    return {{"ok", false}};
  }
  return c.out;
}

}  // namespace sag::test
