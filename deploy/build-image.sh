#!/bin/sh
# Builds the bha runtime image without pulling any image (no registry needed): a root
# filesystem staged from binaries built on this host, FROM scratch (deploy/Dockerfile.local).
#
#   cargo build --release -p bha-server -p bha-worker
#   deploy/build-image.sh [--bin-dir target/release] [--tag bha:latest]
#
# The image holds bha-server, bha-worker, run-server.sh (as bha-run-server), the project's
# morphologies (data/morphologies/*.json in /usr/share/bha/morphologies), /bin/sh and sleep
# (for run-server.sh), and exactly the shared libraries that `ldd` names for them, copied from
# this host: run it on the kind of machine the binaries were built on. User 10001 (bha), volume
# /runs, port 50051, entrypoint bha-worker: the same as deploy/Dockerfile. Debug information
# is stripped from the copies (the host's binaries are left as they are).
# Prints the image id on the last line of stdout.
set -eu

deploy=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$deploy")
bin_dir="$root/target/release"
tag="bha:latest"

usage() {
  echo "usage: $0 [--bin-dir DIR] [--tag NAME[:TAG]]" >&2
  exit 2
}
while [ $# -gt 0 ]; do
  case "$1" in
    --bin-dir) [ $# -ge 2 ] || usage; bin_dir=$2; shift 2 ;;
    --tag) [ $# -ge 2 ] || usage; tag=$2; shift 2 ;;
    -h|--help) usage ;;
    *) echo "$0: unknown argument $1" >&2; usage ;;
  esac
done

for b in bha-server bha-worker; do
  if [ ! -x "$bin_dir/$b" ]; then
    echo "$0: $bin_dir/$b not found: build it first (cargo build --release -p bha-server -p bha-worker) or give --bin-dir" >&2
    exit 1
  fi
done
command -v docker >/dev/null || { echo "$0: docker not found" >&2; exit 1; }
command -v ldd >/dev/null || { echo "$0: ldd not found" >&2; exit 1; }

stage=$(mktemp -d "${TMPDIR:-/tmp}/bha-image.XXXXXX")
trap 'rm -rf "$stage"' EXIT INT TERM
rootfs="$stage/rootfs"
mkdir -p "$rootfs/usr/local/bin" "$rootfs/bin" "$rootfs/etc" "$rootfs/tmp" \
  "$stage/runs" "$stage/home"
chmod 1777 "$rootfs/tmp"

# A file copied to the same path inside the image, symlinks resolved.
place() {
  mkdir -p "$rootfs$(dirname "$2")"
  cp -L "$1" "$rootfs$2"
}
# The shared libraries (and the loader) an executable needs, as ldd resolves them here.
libraries() {
  ldd "$1" | awk '
    $2 == "=>" && $3 ~ /^\// { print $3; next }
    $1 ~ /^\// { print $1 }'
}

for b in bha-server bha-worker; do
  place "$bin_dir/$b" "/usr/local/bin/$b"
  if command -v strip >/dev/null; then strip --strip-debug "$rootfs/usr/local/bin/$b"; fi
done
cp "$deploy/run-server.sh" "$rootfs/usr/local/bin/bha-run-server"
chmod 0755 "$rootfs/usr/local/bin/bha-run-server"
# The project's six morphologies of the set of nine as files (they are built in as well).
for f in "$root"/data/morphologies/*.json; do
  place "$f" "/usr/share/bha/morphologies/$(basename "$f")"
done
sh_path=$(command -v dash || readlink -f /bin/sh)
sleep_path=$(command -v sleep)
place "$sh_path" /bin/sh
place "$sleep_path" /bin/sleep
for exe in "$bin_dir/bha-server" "$bin_dir/bha-worker" "$sh_path" "$sleep_path"; do
  libs=$(libraries "$exe")
  [ -n "$libs" ] || { echo "$0: ldd names no libraries for $exe" >&2; exit 1; }
  for lib in $libs; do place "$lib" "$lib"; done
done

cat > "$rootfs/etc/passwd" <<'PASSWD'
root:x:0:0:root:/root:/bin/sh
bha:x:10001:10001:bha:/home/bha:/bin/sh
PASSWD
cat > "$rootfs/etc/group" <<'GROUP'
root:x:0:
bha:x:10001:
GROUP
# Service names (compose's `server`, Kubernetes Services) resolve through /etc/hosts and DNS.
echo 'hosts: files dns' > "$rootfs/etc/nsswitch.conf"

cp "$deploy/Dockerfile.local" "$stage/Dockerfile"
previous=$(docker image inspect --format '{{.Id}}' "$tag" 2>/dev/null || true)
# The commit the binaries were built from, as they report it (`bha-server -V`: "bha-server
# 0.1.0 (COMMIT)", "-dirty" appended for a modified tree).
revision=$("$bin_dir/bha-server" -V | sed -n 's/.*(\(.*\)).*/\1/p')
docker build --quiet --tag "$tag" \
  --label "org.opencontainers.image.title=bha" \
  --label "org.opencontainers.image.revision=${revision:-unknown}" \
  --label "org.opencontainers.image.source=deploy/build-image.sh" \
  "$stage"
# The image this tag named before is left untagged: remove it unless a container still uses it.
current=$(docker image inspect --format '{{.Id}}' "$tag")
if [ -n "$previous" ] && [ "$previous" != "$current" ]; then
  docker image rm "$previous" >/dev/null 2>&1 || true
fi
echo "built $tag ($current) from $bin_dir" >&2
