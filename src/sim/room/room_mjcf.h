// A room (room_scene.h) written into the arena's MJCF at set-up: the arena's stool and bottle become the room's
// support and target (the names stay "stool" and "bottle": the rest of sag knows them), the room's bodies are
// added, its light replaces the arena's. The robot's include is rewritten relative to the folder the file is
// written to (MuJoCo 2.2 joins an include to the scene's folder, even an absolute one).
#pragma once

#include <string>

#include "sim/room/room_scene.h"

namespace sag::sim {

// The folder rooms are written to: <temp>/sag-scenes.
std::string roomSceneFolder();
// (the room, the arena's MJCF file, the folder it will be written to) => the scene's MJCF text. Throws InputError
// if the arena lacks a body named "stool" or "bottle" or the light "sun".
std::string roomMjcf(const RoomScene& room, const std::string& arena_path, const std::string& folder);
// Writes the text to <folder>/room-<hash>.xml (the same room, the same file; written atomically, so that a
// campaign's parallel trials can share it) and returns the path.
std::string writeRoomScene(const std::string& mjcf_text, const std::string& folder);

}  // namespace sag::sim
