#!/usr/bin/env bash
# usage: check-deb.sh CMAKE BUILD_DIR VERSION
# Builds pamc-studio_<VERSION>_<arch>.deb with cpack into a temporary folder, checks it with
# dpkg-deb (control fields, files), installs it with dpkg -i into a clean root and runs pamc-cli --help and
# pamc-studio --sim --screenshot from there. Exit 0 pass, 1 fail, 77 skip.
set -uo pipefail

cmake_exe=$1 build=$2 version=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*"; exit 77; }

command -v dpkg-deb >/dev/null || skip "dpkg-deb is not installed"
command -v dpkg >/dev/null || skip "dpkg is not installed"
cpack_exe="$(dirname "$cmake_exe")/cpack"
[ -x "$cpack_exe" ] || cpack_exe=$(command -v cpack) || skip "cpack is not installed"
for exe in pamc-cli pamc-studio; do
  [ -x "$build/bin/$exe" ] || fail "$build/bin/$exe is not built; build it before running this test"
done

work=$(mktemp -d "${TMPDIR:-/tmp}/pamc-deb.XXXXXX")
trap 'rm -rf "$work"' EXIT

arch=$(dpkg --print-architecture)
deb="$work/out/pamc-studio_${version}_${arch}.deb"
"$cpack_exe" -G DEB --config "$build/CPackConfig.cmake" -B "$work/out" >"$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log" >&2; fail "cpack failed"; }
[ -f "$deb" ] || { ls -l "$work/out" >&2; fail "cpack did not write $(basename "$deb")"; }
echo "built $(basename "$deb") ($(stat -c %s "$deb") bytes)"

# Control fields.
info=$(dpkg-deb --info "$deb") || fail "dpkg-deb --info failed"
field() { dpkg-deb --field "$deb" "$1"; }
[ "$(field Package)" = pamc-studio ] || fail "Package is '$(field Package)'"
[ "$(field Version)" = "$version" ] || fail "Version is '$(field Version)', expected $version"
[ "$(field Architecture)" = "$arch" ] || fail "Architecture is '$(field Architecture)'"
depends=$(field Depends)
[ -n "$depends" ] || { echo "$info" >&2; fail "no Depends field"; }
echo "Depends: $depends"
dep_names=" $(tr ',|' '\n\n' <<<"$depends" | sed -E 's/^ *([^ (]+).*/\1/' | tr '\n' ' ')"
depends_on() { [[ "$dep_names" == *" $1 "* ]]; }
# Mesa's GLX driver is loaded at run time (no NEEDED entry): it must be listed explicitly.
for pkg in libgl1 libglx-mesa0 libgl1-mesa-dri; do
  depends_on "$pkg" || fail "Depends lacks $pkg"
done
# Every dependency must be a package known here (this is the distribution the package is for).
for name in $dep_names; do
  dpkg-query -W -f='${Status}' "$name" 2>/dev/null | grep -q "install ok installed" ||
    fail "dependency $name is not an installed package here"
done

# Files.
contents=$(dpkg-deb --contents "$deb") || fail "dpkg-deb --contents failed"
for f in ./usr/bin/pamc-cli ./usr/bin/pamc-studio \
         ./usr/share/applications/pamc-studio.desktop \
         ./usr/share/icons/hicolor/scalable/apps/pamc-studio.svg \
         ./usr/share/metainfo/io.pamc.Studio.metainfo.xml; do
  grep -Eq " $f$" <<<"$contents" || { echo "$contents" >&2; fail "package lacks $f"; }
done
# The icon in the usual hicolor sizes, each a PNG of its stated size (IHDR width and height).
for size in 16 22 24 32 48 64 128 256 512; do
  png=./usr/share/icons/hicolor/${size}x${size}/apps/pamc-studio.png
  grep -Eq " $png$" <<<"$contents" || fail "package lacks $png"
  dims=$(dpkg-deb --fsys-tarfile "$deb" | tar -xOf - "$png" | od -An -tu1 -j16 -N8 | tr -s ' ')
  [ "$dims" = " 0 0 $((size >> 8)) $((size & 255)) 0 0 $((size >> 8)) $((size & 255))" ] ||
    fail "$png is not a ${size}x${size} PNG (IHDR bytes:$dims)"
done
! grep -q "pamc-render-icons" <<<"$contents" || fail "the build-time icon renderer is in the package"
! grep -Eq "\.(a|h|cmake)$| ./usr/include/| ./usr/lib/cmake/" <<<"$contents" ||
  { echo "$contents" >&2; fail "package holds development files"; }

# A clean root: dpkg -i into an empty dpkg database of its own, so the package's files (and
# nothing from the build tree) are what runs below. Its dependencies are this machine's, checked
# above, hence --force-depends.
root="$work/root"
mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates" && touch "$root/var/lib/dpkg/status"
dpkg --root="$root" --log=/dev/null --force-depends --force-not-root --force-script-chrootless -i "$deb" \
  >"$work/dpkg.log" 2>&1 || { cat "$work/dpkg.log" >&2; fail "dpkg -i into $root failed"; }
status=$(dpkg --root="$root" -s pamc-studio 2>/dev/null | sed -n 's/^Status: //p')
[ "$status" = "install ok installed" ] || fail "dpkg --root says pamc-studio is '$status'"
echo "dpkg -i into a clean root: $(dpkg --root="$root" -L pamc-studio | wc -l) paths"
for exe in pamc-cli pamc-studio; do
  if readelf -d "$root/usr/bin/$exe" | grep -E "R(UN)?PATH" | grep -q "$build"; then
    fail "$exe has an RPATH into the build tree"
  fi
done
# Every shared library the binaries link directly must come from a package in Depends.
for exe in pamc-cli pamc-studio; do
  needed=$(readelf -d "$root/usr/bin/$exe" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
  [ -n "$needed" ] || fail "readelf found no NEEDED entries in $exe"
  resolved=$(ldd "$root/usr/bin/$exe") || fail "ldd $exe failed"
  for lib in $needed; do
    path=$(awk -v l="$lib" '$1 == l && $2 == "=>" { print $3 }' <<<"$resolved")
    [ -n "$path" ] && [ "$path" != "not" ] || fail "$exe needs $lib, which is not found on this system"
    owner=""
    for candidate in "$path" "$(realpath "$path")" "/usr$path" "${path#/usr}"; do
      owner=$(dpkg -S "$candidate" 2>/dev/null | head -1 | cut -d: -f1) && [ -n "$owner" ] && break
    done
    [ -n "$owner" ] || fail "no Debian package owns $path ($exe needs $lib)"
    depends_on "$owner" || fail "$exe needs $lib from $owner, which Depends lacks"
  done
  echo "$exe: $(wc -w <<<"$needed") shared libraries, all from packages in Depends"
done
if command -v desktop-file-validate >/dev/null; then
  desktop-file-validate "$root/usr/share/applications/pamc-studio.desktop" || fail "desktop entry is invalid"
fi
grep -q '^Exec=pamc-studio' "$root/usr/share/applications/pamc-studio.desktop" || fail "desktop entry Exec"
grep -q '^Icon=pamc-studio$' "$root/usr/share/applications/pamc-studio.desktop" || fail "desktop entry Icon"
if command -v appstreamcli >/dev/null; then
  appstreamcli validate --no-net "$root/usr/share/metainfo/io.pamc.Studio.metainfo.xml" ||
    fail "AppStream metadata is invalid"
fi
grep -q "<release version=\"$version\"" "$root/usr/share/metainfo/io.pamc.Studio.metainfo.xml" ||
  fail "metainfo has no release $version"

# Settings and history in the temporary folder, never the user's.
export XDG_CONFIG_HOME="$work/config" XDG_DATA_HOME="$work/data" HOME="$work/home" XDG_RUNTIME_DIR="$work/run"
mkdir -p "$HOME" && mkdir -m 700 "$XDG_RUNTIME_DIR"
cd "$work"
help=$("$root/usr/bin/pamc-cli" --help 2>&1)
rc=$?
[ $rc -eq 0 ] || { echo "$help" >&2; fail "pamc-cli --help exited $rc"; }
grep -q "pamc-cli calibrate" <<<"$help" || { echo "$help" >&2; fail "pamc-cli --help does not list calibrate"; }
echo "pamc-cli --help: $(wc -l <<<"$help") lines"
studio_version=$(QT_QPA_PLATFORM=offscreen "$root/usr/bin/pamc-studio" --version) || fail "pamc-studio --version: $studio_version"
[ "$studio_version" = "pamc-studio $version" ] || fail "pamc-studio --version says '$studio_version'"

command -v xvfb-run >/dev/null || skip "xvfb-run is not installed: pamc-studio --screenshot not run (package checks passed)"
shot="$work/studio.png"
out=$(xvfb-run -a -s "-screen 0 1280x1024x24" env QT_QPA_PLATFORM=xcb LIBGL_ALWAYS_SOFTWARE=1 \
      timeout 90 "$root/usr/bin/pamc-studio" --sim --screenshot "$shot" 2>&1)
rc=$?
[ $rc -eq 0 ] || { echo "$out" >&2; fail "pamc-studio --screenshot exited $rc"; }
[ "$(head -c 8 "$shot" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$shot is not a PNG"
size=$(stat -c %s "$shot")
[ "$size" -gt 20000 ] || fail "screenshot is only $size bytes"
echo "pamc-studio --screenshot from the package: $size bytes"
echo "PASS"
