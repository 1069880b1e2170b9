#pragma once
// The optional parts that pull heavy libraries live in plugins, pif's own shared libraries loaded
// on first use: the video decoder (OpenCV videoio with FFmpeg and GStreamer, pif_video.so) and
// the live window (OpenCV highgui with Qt, pif_view.so). Every other command then starts
// without them: 0.04 s and 21 MB instead of 0.28 s and 88 MB, measured on `pif version`.
#include <initializer_list>
#include <string>
#include <utility>

#include "pif/util/status.h"

namespace pif {

// Loads `pif_<name>.so` once (later calls return the same handle): beside the running
// executable, else in the build tree it was built in. NotFound naming the places looked in and
// the loader's reason.
Status LoadPlugin(const std::string& name, void** handle);

// The address of `symbol` in a loaded plugin; Internal when it is missing (a stale plugin).
Status PluginSymbol(void* handle, const char* symbol, void** address);

// LoadPlugin, then the address of each (symbol, where to put it).
Status LoadPluginSymbols(const std::string& name,
                         std::initializer_list<std::pair<const char*, void**>> symbols);

}  // namespace pif
