// The scenario's configuration tables (config/defaults.yaml documents every key): one table per component's
// parameter struct, each row a key, the field it fills, its unit and its range (common/config_table.h).
// Adding a key is one line in config/defaults.yaml and one row here; `sag info --keys` lists them all, and the
// fuzzers' dictionaries are generated from them (tests/fuzz/gen_dict.cpp).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "app/scenario.h"
#include "common/config_table.h"

namespace sag::app {

// Keys that are not one field: read here, then spread over the scenario by the loader (scenario.cpp).
struct KeyStaging {
  std::string hold_posture = "initial";               // arm.hold_posture: initial, home or retract
  Eigen::Vector3d hsv_min = Eigen::Vector3d::Zero();  // vision.hsv_min/max: the segmentation's HSV box
  Eigen::Vector3d hsv_max = Eigen::Vector3d::Zero();
  sim::SpringPush person_push;                         // person_push.*: every person's push but its start and move
  double person_push_distance_m = 0;                  // person_push.distance_m: a push's move scaled to this (0: as written)
  std::vector<sim::PersonScript> people;              // people (their pushes from person_push.*)
  int throw_count = 0;                                // throws.*: count throws every interval_s from the first
  double throw_interval_s = 1;
  sim::Throw first_throw;
};

// Reads every row of every table into `s` and `staged` (the robot's, then the simulation's).
void bindRobotTables(const Config& c, Scenario& s, KeyStaging& staged);
void bindSimTables(const Config& c, Scenario& s, KeyStaging& staged);
// Every row of those tables, in that order (a scenario's keys: scenarioKeys() in scenario.h).
void robotTableKeys(std::vector<KeyInfo>& out);
void simTableKeys(std::vector<KeyInfo>& out);

// The structured lists' readers (scenario_lists.cpp): each error names the key, its list index and the field.
std::vector<sim::Push> parsePushes(const Config& c, const std::string& key);
std::vector<sim::ObjectMove> parseObjectMoves(const Config& c, const std::string& key);
std::vector<sim::Kick> parseKicks(const Config& c, const std::string& key);
std::vector<sim::PersonScript> parsePeople(const Config& c, const std::string& key, const sim::SpringPush& push0,
                                           double distance_m);
std::vector<Check> parseChecks(const Config& c, const std::string& key);

// A generated room (scene.generate, scenario_room.cpp): drawn, written as the scene's MJCF, its support, target and
// person set; the error names the key. After scene_path is made absolute.
void deriveRoom(const Config& c, Scenario& s);

}  // namespace sag::app
