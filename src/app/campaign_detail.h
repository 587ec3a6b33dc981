// The helpers shared by the campaign's files (campaign*.cpp; the public interface is app/campaign.h): number and
// YAML checks, the trials' folders and --set arguments, a trial's record from its run folder, campaign.json's
// results block and files. Internal to src/app/.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "app/campaign.h"
#include "common/config.h"

namespace sag::app::campaign_detail {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;
inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;

bool parseNumber(const std::string& s, double& out);
bool isIntegerScalar(const YAML::Node& n);
bool isNumberScalar(const YAML::Node& n);
std::string fmt(const char* f, double v);
std::vector<std::string> randomSets(const std::vector<RandomizeSpec>& specs, const std::vector<double>& values,
                                    const Config& base);
std::uint64_t fnv1a(const char* p, size_t n, std::uint64_t h = kFnvOffset);  // FNV-1a 64
std::string hex16(std::uint64_t h);
std::string trialDir(int index);
std::string selfExe();
void flattenMetrics(const nlohmann::json& j, const std::string& prefix, ojson& out);
std::string lastLine(const fs::path& file);
ojson trialRecord(const TrialPlan& t, const std::vector<RandomizeSpec>& specs, const std::string& config,
                  const std::string& rerun, const fs::path& dir, int status, bool spawned,
                  const std::string& spawn_error, double wall);
std::string etaText(double s);
ojson compareJson(const CampaignPlan& plan);
void addResults(ojson& c, std::vector<ojson> trials, double total_wall, double slot_time, double resumed_wall = 0);
void writeOutputs(const fs::path& out, const ojson& campaign);
ojson loadCampaignJson(const std::string& dir);

}  // namespace sag::app::campaign_detail
