# Shell helpers shared by the set-up scripts (sourced, not run):
#   apt_install PKG...   install Debian packages with apt-get (as root, else with sudo), running
#                        `apt-get update` first only when the plain install fails
#   with_lock NAME CMD.. run CMD under an exclusive lock (flock) named NAME, so that several
#                        checkouts sharing one venv or one apt database set up one at a time
#   log MSG              print "[<script>] MSG" to stderr
# Every set-up script is idempotent: a second run only checks and returns quickly.

log() { echo "[$(basename "$0" .sh)] $*" >&2; }

apt_install() {
    local sudo=""
    [[ $(id -u) -ne 0 ]] && sudo="sudo"
    if ! command -v apt-get >/dev/null 2>&1; then
        log "error: no apt-get on this machine; install $* yourself"
        return 1
    fi
    log "apt-get install $*"
    if ! DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "$@" >/dev/null 2>&1; then
        DEBIAN_FRONTEND=noninteractive $sudo apt-get update >/dev/null
        DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "$@"
    fi
}

with_lock() {
    local name="$1"; shift
    local lock="${TMPDIR:-/tmp}/epbr-setup-$name.lock"
    ( flock 9; "$@" ) 9>"$lock"
}
