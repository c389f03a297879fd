// `cellproj view` in a real window: under Xvfb (Debian's xvfb), the screen
// is captured with xwd (x11-apps) once the window reports its first frame,
// and the window's pixels are held against `cellproj render`'s PNG of the
// same scene (both composite over the background and encode sRGB).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "engine/io/image_io.h"
#include "support/files.h"

namespace {

// The 8-bit RGB pixels of an XWD ZPixmap (xwd's format: a big-endian
// header of 25 words, the colour map, then the rows).
struct Screen {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return &rgb[3 * (size_t(y) * width + x)]; }
};

Screen readXwd(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  Screen screen;
  if (bytes.size() < 100) return screen;
  auto word = [&](int k) {
    const unsigned char* p = &bytes[4 * k];
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
  };
  const uint32_t headerSize = word(0), width = word(4), height = word(5), byteOrder = word(7);
  const uint32_t bitsPerPixel = word(11), bytesPerLine = word(12), colors = word(19);
  const size_t start = size_t(headerSize) + size_t(colors) * 12;
  if ((bitsPerPixel != 24 && bitsPerPixel != 32) || width > 4096 || height > 4096 ||
      bytes.size() < start + size_t(bytesPerLine) * height)
    return screen;
  screen.width = int(width);
  screen.height = int(height);
  screen.rgb.resize(size_t(3) * width * height);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) {
      const unsigned char* p = &bytes[start + size_t(y) * bytesPerLine + size_t(x) * (bitsPerPixel / 8)];
      unsigned char* out = &screen.rgb[3 * (size_t(y) * width + x)];
      // Least significant byte first: blue, green, red (masks 0xff0000 red).
      out[0] = byteOrder == 0 ? p[2] : p[bitsPerPixel / 8 - 3];
      out[1] = p[1];
      out[2] = byteOrder == 0 ? p[0] : p[bitsPerPixel / 8 - 1];
    }
  return screen;
}

// The 3 x 3 x 3 box with a linear field, seen from a corner: the
// transfer function's three extinctions, the window's size, and [render]
// lines (thick-exact unless they say otherwise).
std::string boxScene(const std::string& taus, int width, int height, const std::string& render) {
  double tau[3];
  std::sscanf(taus.c_str(), "[%lf, %lf, %lf]", &tau[0], &tau[1], &tau[2]);
  char text[1024];
  std::snprintf(text, sizeof text,
                "[mesh]\ngenerator = \"box\"\n[mesh.params]\ncells = [3, 3, 3]\ngradient = [0.3, -0.4, 0.8]\n"
                "[transfer]\npoints = [[-0.4, 0.1, 0.2, 0.9, %g], [0.3, 0.9, 0.9, 0.9, %g], [1.2, 0.9, 0.1, 0.1, %g]]\n"
                "[camera]\neye = [2.6, -1.9, 2.2]\nlook_at = [0.5, 0.5, 0.5]\nfov_y = 40.0\nwidth = %d\nheight = %d\n"
                "[render]\ncolor = \"thick-exact\"\n%s",
                tau[0], tau[1], tau[2], width, height, render.c_str());
  return text;
}

int runShell(const std::string& script) {
  const std::string path = cellproj::testing::writeTempFile("view.sh", script);
  const int status = std::system(("bash " + path).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CellprojView, WindowShowsWhatRenderWrites) {
  if (std::system("command -v xvfb-run >/dev/null && command -v xwd >/dev/null") != 0)
    GTEST_SKIP() << "xvfb-run or xwd missing (bootstrap.sh installs xvfb and x11-apps)";
  const std::string scene = cellproj::testing::writeTempFile(
      "view_box.toml", boxScene("[0.5, 2.5, 6.0]", 64, 48,
                                "subdivide = \"tets\"\nsort = \"centroid\"\nbackground = [0.6, 0.1, 0.0]\n"));
  const std::string dir = ::testing::TempDir();
  const std::string png = dir + "cellproj_view_box.png", xwd = dir + "cellproj_view_box.xwd",
                    fifo = dir + "cellproj_view_fifo", log = dir + "cellproj_view_log.txt";
  const std::string binary = CELLPROJ_BINARY;
  ASSERT_EQ(runShell(binary + " render " + scene + " -o " + png + " 2>/dev/null"), 0);
  // The window stays up until the screen is captured: the script waits for
  // the first-frame line, captures, then closes the window with SIGTERM
  // (view ends its loop as if Q were pressed) and passes on view's exit
  // status: 1 if the validation layer said anything.
  const std::string inner = "rm -f " + fifo + "; mkfifo " + fifo + "; CELLPROJ_VALIDATION=1 " + binary + " view " +
                            scene + " --no-panel --frames 100000 >" + fifo + " 2>" + log + " & pid=$!; read line <" + fifo +
                            "; xwd -root -silent >" + xwd + "; kill $pid; wait $pid";
  EXPECT_EQ(runShell("xvfb-run -a -s '-screen 0 96x72x24' bash -c '" + inner + "'"), 0)
      << std::ifstream(log).rdbuf();
  const Screen screen = readXwd(xwd);
  ASSERT_EQ(screen.width, 96) << "no screen capture";
  const cellproj::Image expected = cellproj::readImage(png);
  ASSERT_EQ(expected.width, 64);
  // Xvfb without a window manager puts the window at (0, 0), at its size.
  int compared = 0, off = 0;
  for (int y = 0; y < expected.height; ++y)
    for (int x = 0; x < expected.width; ++x) {
      const glm::vec4 e = expected.at(x, y);
      const unsigned char* got = screen.at(x, y);
      for (int c = 0; c < 3; ++c) {
        const double linear = std::clamp(double(e[c]), 0.0, 1.0);
        const int want = int(std::lround(255.0 * cellproj::linearToSrgb(linear)));
        // Both are 8-bit sRGB of the same linear value, rounded apart by
        // at most a level or two (the PNG's float round trip, the blit's
        // conversion).
        off += std::abs(int(got[c]) - want) > 2;
        ++compared;
      }
    }
  EXPECT_EQ(off, 0) << "of " << compared << " channel values";
  // The background corner, and something of the box in the middle.
  EXPECT_NEAR(screen.at(0, 0)[0], 203, 2);
  EXPECT_NEAR(screen.at(0, 0)[1], 89, 2);
  EXPECT_NE(screen.at(32, 24)[0], screen.at(0, 0)[0]);
}

// Runs `view ARGS` (validation on, the panel's layout printed, screenshots
// into dir) under Xvfb on a 640 x 480 screen, and `actions` (bash) once the
// first frame is up. The script's helpers: `centre NAME` prints the middle
// of a panel widget's box, `shot` presses F12 and waits for the screenshot
// line, `logged TEXT` waits (up to 60 s) until view's stderr has TEXT, so
// that the next pointer move does not overtake a slow frame (ImGui reads
// the pointer where it is at the frame, not where it was at the click),
// `$wid` is the window. stdout's lines go to dir/lines.txt, stderr to
// dir/log.txt. Returns the script's exit status: view's (1 on a validation
// message).
int drivePanel(const std::string& dir, const std::string& viewArgs, const std::string& actions) {
  const std::string script = R"(set -u
dir=)" + dir + R"(; fifo=$dir/fifo; rm -f $fifo; mkfifo $fifo
CELLPROJ_VALIDATION=1 CELLPROJ_VIEW_LAYOUT=1 )" + std::string(CELLPROJ_BINARY) + " view " + viewArgs +
                             R"( --shots $dir --frames 100000 >$fifo 2>$dir/log.txt & pid=$!
exec 3<$fifo
while read -t 120 line <&3; do echo "$line" >>$dir/lines.txt; case "$line" in *"first frame"*) break;; esac; done
centre() { awk -v name="'$1'" '$4 == name || $4" "$5 == name { n = NF; print int(($(n-3) + $(n-1)) / 2), int(($(n-2) + $(n)) / 2) }' $dir/lines.txt; }
shot() { xdotool key F12; read -t 120 line <&3; echo "$line" >>$dir/lines.txt; }
logged() { for i in $(seq 600); do grep -qF "$1" $dir/log.txt && return; sleep 0.1; done; }
wid=$(xdotool search --name "cellproj view" | head -1)
)" + actions + R"(
kill $pid; wait $pid
)";
  return runShell("xvfb-run -a -s '-screen 0 640x480x24' bash " + cellproj::testing::writeTempFile("panel.sh", script));
}

std::string fileText(const std::string& path) {
  std::ifstream file(path);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

TEST(CellprojView, PanelChangesTheMethodAndOpacityAndTheWindowRendersAtItsSize) {
  // The panel driven as a user would, with xdotool under Xvfb: a click on
  // the pixel-exact button, a drag of the opacity curve's middle point, F12
  // for screenshots, and the window resized. Each screenshot (EXR and PNG)
  // is the frame the window shows, read back.
  if (std::system("command -v xvfb-run >/dev/null && command -v xdotool >/dev/null") != 0)
    GTEST_SKIP() << "xvfb-run or xdotool missing (bootstrap.sh installs xvfb and xdotool)";
  const std::string scene = cellproj::testing::writeTempFile(
      "panel_box.toml", boxScene("[0.2, 0.6, 1.0]", 400, 300, "subdivide = \"problem\"\nsort = \"mpvonc\"\n"));
  const std::string dir = ::testing::TempDir() + "cellproj_panel/";
  const std::string binary = CELLPROJ_BINARY;
  ASSERT_EQ(runShell("rm -rf " + dir + " && mkdir -p " + dir), 0);
  const std::string actions = R"(xdotool mousemove $(centre "color pixel-exact"); sleep 1; xdotool click 1
for i in $(seq 200); do xdotool getwindowname $wid | grep -q pixel-exact && break; sleep 0.1; done
xdotool getwindowname $wid >>$dir/lines.txt
shot
set -- $(centre "point 1") $(awk '$4 == "'"'"'opacity'"'"'" { print $(NF-2) + 8 }' $dir/lines.txt)
xdotool mousemove $1 $2; sleep 1; xdotool mousedown 1; sleep 1; xdotool mousemove $1 $3; sleep 1
xdotool mouseup 1; sleep 1
shot
xdotool windowsize $wid 200 150; sleep 1
xdotool mousemove 150 100; shot)";
  EXPECT_EQ(drivePanel(dir, scene, actions), 0) << fileText(dir + "log.txt");
  const std::string lines = fileText(dir + "lines.txt");
  for (int k = 1; k <= 3; ++k) {
    const std::string base = dir + "cellproj_view_00" + std::to_string(k);
    ASSERT_NE(lines.find("wrote " + base + ".exr and " + base + ".png"), std::string::npos) << lines;
    ASSERT_TRUE(std::ifstream(base + ".png").good()) << base;
  }
  EXPECT_NE(lines.find("pixel-exact - "), std::string::npos) << "the title names the method: " << lines;
  // The first screenshot is what `render` draws with pixel-exact.
  const std::string expected = dir + "expected.exr";
  ASSERT_EQ(runShell(binary + " render " + scene + " -o " + expected + " --set render.color=pixel-exact 2>/dev/null"), 0);
  const cellproj::Image first = cellproj::readImage(dir + "cellproj_view_001.exr");
  ASSERT_EQ(first.width, 400);
  EXPECT_LT(cellproj::compareImages(first, cellproj::readImage(expected)).max, 1e-6);
  // Dragging the middle point to the top of the curve's box (0.6 to about
  // 1.2) raised the extinction: more opaque.
  const cellproj::Image second = cellproj::readImage(dir + "cellproj_view_002.exr");
  ASSERT_EQ(second.width, 400);
  auto meanAlpha = [](const cellproj::Image& image) {
    double sum = 0;
    for (const glm::vec4& p : image.pixels) sum += p.a;
    return sum / double(image.pixels.size());
  };
  EXPECT_GT(meanAlpha(second), meanAlpha(first) * 1.2) << meanAlpha(first);
  // The resized window renders at its own size.
  const cellproj::Image third = cellproj::readImage(dir + "cellproj_view_003.exr");
  EXPECT_EQ(third.width, 200);
  EXPECT_EQ(third.height, 150);
}

TEST(CellprojView, PanelTimeStepAndFieldReadTheMeshAgain) {
  // z1plt.silo opens at its last state (11 of 12) and its first field; a
  // click on disp_mag in the panel's field list renders that field, the
  // transfer function stretched over its range; a click at the left end of
  // the time step slider reads state 0. The loader says each.
  if (std::system("command -v xvfb-run >/dev/null && command -v xdotool >/dev/null") != 0)
    GTEST_SKIP() << "xvfb-run or xdotool missing (bootstrap.sh installs xvfb and xdotool)";
  const std::string dir = ::testing::TempDir() + "cellproj_panel_time/";
  ASSERT_EQ(runShell("rm -rf " + dir + " && mkdir -p " + dir), 0);
  const std::string actions = R"(xdotool mousemove $(centre "field disp_mag"); sleep 1; xdotool click 1
logged "field disp_mag"; sleep 1
set -- $(centre "time step")
xdotool mousemove $(awk '$4" "$5 == "'"'"'time step'"'"'" { print $(NF-3) + 3 }' $dir/lines.txt) $2; sleep 1
xdotool click 1
logged "time step 0 of 12"
xdotool mousemove 350 250; shot)";
  EXPECT_EQ(drivePanel(dir,
                       cellproj::testing::dataPath("z1plt_silo/z1plt.silo") +
                           " --set camera.width=400 --set camera.height=300",
                       actions),
            0)
      << fileText(dir + "log.txt");
  const std::string log = fileText(dir + "log.txt");
  EXPECT_NE(log.find("time step 11 of 12"), std::string::npos) << log;
  EXPECT_NE(log.find("field disp_mag, the transfer function over [0, 5.04246]"), std::string::npos) << log;
  EXPECT_NE(log.find("time step 0 of 12 (t = 2.48211e-05)"), std::string::npos) << log;
}

}  // namespace
