// Test helper: a page rendered by Debian's headless Chromium, no network, a fresh profile.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <string>

namespace silo::reports::testing {

inline int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline const std::string& ChromiumFlags() {
  static const std::string flags =
      "--headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--disable-dev-shm-usage --user-data-dir=";
  return flags;
}

/// Writes the DOM Chromium built for `html` to `dom` and a screenshot to `png`; returns 0 if both
/// Chromium calls succeeded. `scratch` is a folder for the profiles and logs.
inline int RenderInChromium(const std::string& html, const std::string& dom, const std::string& png,
                            const std::string& scratch, int height) {
  const int a =
      Shell("timeout 60 chromium " + ChromiumFlags() + scratch + "/profile_dom --dump-dom file://" +
            html + " > " + dom + " 2> " + scratch + "/chromium_dom.err");
  const int b = Shell("timeout 60 chromium " + ChromiumFlags() + scratch +
                      "/profile_png --screenshot=" + png + " --window-size=1200," +
                      std::to_string(height) + " --hide-scrollbars file://" + html +
                      " > /dev/null 2> " + scratch + "/chromium_png.err");
  return a != 0 ? a : b;
}

}  // namespace silo::reports::testing
