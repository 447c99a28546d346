# Sourced by the build scripts: `log` and `apt_install PACKAGE...` (apt-get update once, then
# a quiet install; sudo unless root).
log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

apt_install() {
  [ $# -gt 0 ] || return 0
  log "apt-get install $*"
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}
