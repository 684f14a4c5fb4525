#!/bin/sh
# Project-local lavapipe from Mesa >= 25 (Debian bookworm-backports) for systems whose Mesa is
# older, without touching the system's Mesa (its GL and GPU drivers stay as they are).
#
#   tools/mesa-local.sh setup [DIR]   fetch mesa-vulkan-drivers from bookworm-backports, extract
#                                     only libvulkan_lvp.so into DIR (default target/mesa25) and
#                                     write DIR/lvp_icd.json; does nothing when that is done.
#                                     Never fails the build: on any problem it says why and the
#                                     system's Mesa is used.
#   tools/mesa-local.sh env [DIR]     print the environment assignments that select the local
#                                     copy (for `env $(tools/mesa-local.sh env) cmd`), or nothing.
#
# Skipped (the system's Mesa is used) when SHADELAB_SYSTEM_MESA=1, when VK_DRIVER_FILES or
# VK_ICD_FILENAMES is already set, or when the installed mesa-vulkan-drivers is >= 25.
set -u

MIN_VERSION=25~
SUITE=bookworm-backports
SOURCES=/etc/apt/sources.list.d/shadelab-backports.sources

mode=${1:-setup}
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${2:-$root/target/mesa25}
case $dir in /*) ;; *) dir=$PWD/$dir ;; esac
icd=$dir/lvp_icd.json
lib=$dir/libvulkan_lvp.so

say() { echo "mesa-local: $*" >&2; }
fallback() { say "$*"; say "falling back to the system's Mesa ($(system_version || echo 'not installed'))"; exit 0; }
system_version() { dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null; }

# Prints why the local copy is not wanted; silent (status 1) when it is.
skip_reason() {
    case ${SHADELAB_SYSTEM_MESA:-} in 1|true|yes|on) echo "SHADELAB_SYSTEM_MESA=$SHADELAB_SYSTEM_MESA"; return 0 ;; esac
    if [ -n "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ]; then
        echo "VK_DRIVER_FILES/VK_ICD_FILENAMES already set"; return 0
    fi
    command -v dpkg >/dev/null 2>&1 || { echo "not a Debian system"; return 0; }
    v=$(system_version)
    if [ -n "$v" ] && dpkg --compare-versions "$v" ge "$MIN_VERSION"; then
        echo "system mesa-vulkan-drivers $v is new enough"; return 0
    fi
    return 1
}

# The local copy is usable: manifest present and pointing at this directory's library.
ready() { [ -f "$icd" ] && [ -f "$lib" ] && grep -q "\"$lib\"" "$icd"; }

case $mode in
env)
    if ! skip_reason >/dev/null && ready; then
        # NODEVICE_SELECT: keep the system Mesa's implicit device-select layer out of the way.
        echo "VK_DRIVER_FILES=$icd NODEVICE_SELECT=1"
    fi
    exit 0 ;;
setup) ;;
*) echo "usage: $0 setup|env [DIR]" >&2; exit 2 ;;
esac

if reason=$(skip_reason); then say "using the system's Mesa: $reason"; exit 0; fi
if ready; then say "lavapipe from $icd"; exit 0; fi

. /etc/os-release 2>/dev/null
[ "${VERSION_CODENAME:-}" = bookworm ] || fallback "no recipe for ${PRETTY_NAME:-this system} (only Debian 12 bookworm)"
command -v apt-get >/dev/null 2>&1 || fallback "apt-get not found"

start=$(date +%s)
apt_opts="-q -o Acquire::Retries=1 -o Acquire::http::Timeout=30 -o DPkg::Lock::Timeout=120"
# Candidate version from bookworm-backports, or nothing.
bpo_version() {
    apt-cache madison mesa-vulkan-drivers 2>/dev/null |
        awk -F'|' -v s=" $SUITE/" 'index($3, s) { gsub(/ /, "", $2); print $2; exit }'
}

# Refreshes apt's lists for $SUITE (adding $SOURCES when the suite is not configured); root only.
updated=
update_lists() {
    updated=1
    [ "$(id -u)" -eq 0 ] ||
        fallback "$SUITE's lists are missing or stale; run 'make mesa' as root once (it adds $SOURCES)"
    if [ ! -f "$SOURCES" ] && grep -rqs "$SUITE" /etc/apt/sources.list /etc/apt/sources.list.d/; then
        say "apt-get update ($SUITE is configured elsewhere)"
        apt-get $apt_opts --error-on=any update >/dev/null || fallback "apt-get update failed (network?)"
        return
    fi
    if [ ! -f "$SOURCES" ]; then
        say "adding $SOURCES"
        cat > "$SOURCES" <<EOF || fallback "cannot write $SOURCES"
# Added by shadelab (tools/mesa-local.sh): Mesa 25's lavapipe is extracted into the project
# (target/mesa25); nothing is installed from this suite (backports have priority 100).
Types: deb
URIs: http://deb.debian.org/debian
Suites: $SUITE
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
    fi
    # Only this source: the other lists stay as they are, and a broken third-party source
    # cannot fail this step.
    say "apt-get update ($SUITE only)"
    apt-get $apt_opts --error-on=any -o Dir::Etc::sourcelist="$SOURCES" -o Dir::Etc::sourceparts=- \
        -o APT::Get::List-Cleanup=0 update >/dev/null || fallback "apt-get update of $SUITE failed (network?)"
}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/shadelab-mesa.XXXXXX") || fallback "mktemp failed"
trap 'rm -rf "$tmp"' EXIT
# apt verifies the .deb against the signed Release file; the sandbox user (_apt) cannot write
# into a root-only temporary directory, hence Sandbox::User=root when root.
sandbox=; [ "$(id -u)" -eq 0 ] && sandbox="-o APT::Sandbox::User=root"
download() {
    ver=$(bpo_version)
    [ -n "$ver" ] || return 1
    dpkg --compare-versions "$ver" ge "$MIN_VERSION" ||
        fallback "$SUITE offers mesa-vulkan-drivers $ver (< 25)"
    say "downloading mesa-vulkan-drivers $ver"
    (cd "$tmp" && apt-get $apt_opts $sandbox download "mesa-vulkan-drivers=$ver" >/dev/null)
}
# Stale lists (backports replaced the version) get one refresh and a second try.
if ! download; then
    [ -z "$updated" ] && update_lists
    download || fallback "could not download mesa-vulkan-drivers from $SUITE${ver:+ ($ver)} (network?)"
fi
deb=$(ls "$tmp"/mesa-vulkan-drivers_*.deb 2>/dev/null | head -n 1)
[ -n "$deb" ] || fallback "download produced no .deb"
mkdir -p "$tmp/x" &&
    dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp/x" --wildcards \
        './usr/lib/*/libvulkan_lvp.so' './usr/share/vulkan/icd.d/lvp_icd*.json' \
        ./usr/share/doc/mesa-vulkan-drivers/copyright ||
    fallback "extracting $deb failed"
so=$(ls "$tmp"/x/usr/lib/*/libvulkan_lvp.so | head -n 1)
pkg_icd=$(ls "$tmp"/x/usr/share/vulkan/icd.d/lvp_icd*.json | head -n 1)
api=$(sed -n 's/.*"api_version"[^"]*"\([0-9.]*\)".*/\1/p' "$pkg_icd" | head -n 1)
[ -n "$api" ] || fallback "no api_version in $pkg_icd"

# Every library the ICD needs must come from the system, with every symbol it uses.
problems=$(ldd -r "$so" 2>&1 | grep -E 'not found|undefined symbol|version .* not found')
[ -z "$problems" ] || fallback "lavapipe $ver needs libraries this system lacks:
$problems"

mkdir -p "$dir" || fallback "cannot create $dir"
cp "$so" "$lib.tmp" && mv -f "$lib.tmp" "$lib" &&
    cp "$tmp/x/usr/share/doc/mesa-vulkan-drivers/copyright" "$dir/copyright" ||
    fallback "cannot write $dir"
# Written last, atomically: its presence means the copy is complete.
cat > "$icd.tmp" <<EOF
{
    "file_format_version": "1.0.0",
    "ICD": {
        "library_path": "$lib",
        "api_version": "$api"
    }
}
EOF
echo "$ver" > "$dir/VERSION"
mv -f "$icd.tmp" "$icd" || fallback "cannot write $icd"
say "lavapipe from mesa-vulkan-drivers $ver in $dir ($(du -sh "$dir" | cut -f1), $(($(date +%s) - start)) s); ICD $icd"
