# shellcheck shell=bash
# Shared by the test scripts (sourced, after `cd` to the repository): `log` and `die` under
# the script's name, Debian packages installed when missing, and the release binary.
#
#   source scripts/lib.sh; script_init NAME
#   apt_install [--no-daemons] PACKAGE …   # root only; --no-daemons keeps the packages'
#                                          # maintainer scripts from starting daemons
#   pushrod_binary                         # sets PUSHROD (absolute), built when missing

script_init() {
    SCRIPT_NAME=$1
    SCRIPT_START=$(date +%s)
}

log() { printf '[%s %3ds] %s\n' "$SCRIPT_NAME" "$(($(date +%s) - SCRIPT_START))" "$*"; }

die() {
    printf '[%s] FAIL: %s\n' "$SCRIPT_NAME" "$*" >&2
    exit 1
}

apt_install() {
    local policy="" no_daemons=0
    if [[ $1 == --no-daemons ]]; then
        no_daemons=1
        shift
    fi
    [[ $(id -u) == 0 ]] || die "$* missing; install it (apt-get install $*) or run as root"
    if [[ $no_daemons == 1 ]]; then
        if [[ ! -e /usr/sbin/policy-rc.d ]]; then
            policy=/usr/sbin/policy-rc.d
            printf '#!/bin/sh\nexit 101\n' > "$policy"
            chmod 755 "$policy"
        fi
    fi
    log "installing $* with apt-get"
    local aptlog ok=1
    aptlog=$(mktemp "/tmp/$SCRIPT_NAME-apt.XXXXXX.log")
    DEBIAN_FRONTEND=noninteractive apt-get update -qq > "$aptlog" 2>&1 &&
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@" \
            >> "$aptlog" 2>&1 || ok=0
    [[ -n $policy ]] && rm -f "$policy"
    if [[ $ok == 0 ]]; then
        tail -n 30 "$aptlog" >&2 || true
        die "apt-get install $* failed (log above: $aptlog)"
    fi
    rm -f "$aptlog"
}

pushrod_binary() {
    PUSHROD=${PUSHROD:-${CARGO_TARGET_DIR:-target}/release/pushrod}
    if [[ ! -x $PUSHROD ]]; then
        log "building $PUSHROD (cargo build --release)"
        cargo build --release --quiet
    fi
    [[ -x $PUSHROD ]] || die "no pushrod binary at $PUSHROD"
    PUSHROD=$(realpath "$PUSHROD")
}
