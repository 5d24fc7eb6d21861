#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A single-node Slurm on this machine, for tests and for trying `xplore sweep --backend
# slurm` without a cluster: installs munge, slurmctld, slurmd and the client commands
# (Debian 12 packages), writes a minimal slurm.conf (this host as controller and as the
# one compute node, with its CPUs and memory, one partition "debug"), starts munged,
# slurmctld and slurmd as plain daemons (no systemd, no cgroups) and waits until the node
# is idle. Needs root. Safe to run again: what is installed, written or running is left
# as it is (a changed configuration restarts the daemons).
#
#   packaging/slurm-local.sh          # install, configure, start; prints SLURM_CONF=...
#   packaging/slurm-local.sh stop     # stops the daemons it started
#   packaging/slurm-local.sh status   # exit 0 when the node is up and idle or busy
#
# Everything lives under $XPLORE_SLURM_DIR (default /var/lib/xplore-slurm): slurm.conf,
# state, spool, pid and log files. slurmctld listens on $XPLORE_SLURM_PORT (default 6817),
# slurmd on the port after it. /etc/slurm/slurm.conf is made a link to that
# slurm.conf unless another configuration is already there; otherwise use the printed
# SLURM_CONF. Exit status 3: this machine cannot run Slurm (no cgroup filesystem, slurmd
# cannot describe it); 4: the daemons as configured here did not start or the node did not
# come up (a fault of this script's configuration; the reason and logs are printed).
#
# slurmd 22.05 loads a cgroup plugin even with proctrack/linuxproc and task/none, so it
# needs a cgroup filesystem at /sys/fs/cgroup (cgroup v2, or v1's tmpfs holding the
# systemd hierarchy) though it puts nothing there. Where there is none (a chroot, say),
# XPLORE_SLURM_MOUNT_CGROUP=1 mounts a minimal v1 layout (unmounted again by stop).
set -euo pipefail

dir=${XPLORE_SLURM_DIR:-/var/lib/xplore-slurm}
conf=$dir/slurm.conf
port=${XPLORE_SLURM_PORT:-6817}
action=${1:-start}
export SLURM_CONF=$conf

say() { echo "slurm-local: $*" >&2; }
die() { say "$1"; exit "${2:-1}"; }

alive() { [[ -f $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

# stops the daemon whose pid file is $1 (TERM, then KILL after 10 s)
stop_daemon() {
  local pidfile=$1 pid
  alive "$pidfile" || { rm -f "$pidfile"; return 0; }
  pid=$(cat "$pidfile")
  kill "$pid" 2>/dev/null || true
  for _ in $(seq 1 100); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -9 "$pid" 2>/dev/null || true
  rm -f "$pidfile"
}

stop_all() {
  stop_daemon "$dir/run/slurmd.pid"
  stop_daemon "$dir/run/slurmctld.pid"
  # munged only where this script started it
  [[ -f $dir/run/munged.ours ]] && stop_daemon /run/munge/munged.pid && rm -f "$dir/run/munged.ours"
  if [[ -f $dir/run/cgroup.ours ]]; then
    umount /sys/fs/cgroup/systemd 2>/dev/null || true
    umount /sys/fs/cgroup 2>/dev/null || true
    rm -f "$dir/run/cgroup.ours"
  fi
  if [[ -f $dir/run/sysfs.ours ]]; then
    umount /sys 2>/dev/null || true
    rm -f "$dir/run/sysfs.ours"
  fi
  return 0
}

node_state() { sinfo -h -N -o %T 2>/dev/null | head -n 1 || true; }

case $action in
  stop)
    stop_all
    say "stopped"
    exit 0
    ;;
  status)
    # without our slurmctld, sinfo would retry its controller for 9 s before saying so
    state=""
    alive "$dir/run/slurmctld.pid" && state=$(node_state)
    echo "${state:-down}"
    [[ $state == idle* || $state == mix* || $state == alloc* ]]
    exit
    ;;
  start) ;;
  *) die "usage: slurm-local.sh [start|stop|status]" 2 ;;
esac

[[ $(id -u) -eq 0 ]] || die "needs root (it installs packages and starts slurmd)" 2

# --- packages ------------------------------------------------------------------------
packages=(munge slurmctld slurmd slurm-client)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} > 0)); then
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# --- munge -----------------------------------------------------------------------------
if [[ ! -s /etc/munge/munge.key ]]; then
  say "creating /etc/munge/munge.key"
  install -d -o munge -g munge -m 0700 /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
fi
install -d -o munge -g munge -m 0755 /run/munge
install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
mkdir -p "$dir/run" "$dir/log" "$dir/state" "$dir/spool"
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  say "starting munged"
  runuser -u munge -- /usr/sbin/munged >"$dir/log/munged.start" 2>&1 ||
    die "munged did not start: $(cat "$dir/log/munged.start")" 4
  touch "$dir/run/munged.ours"
  for _ in $(seq 1 50); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
    sleep 0.1
  done
  munge -n | unmunge >/dev/null 2>&1 || die "munged runs but does not answer: $(tail -n 5 /var/log/munge/munged.log 2>/dev/null)" 4
fi

# --- a cgroup filesystem for slurmd's cgroup plugin --------------------------------------
cgroup_fs=$(stat -f -c %T /sys/fs/cgroup 2>/dev/null || true)
if [[ $cgroup_fs != cgroup2fs ]] && ! mountpoint -q /sys/fs/cgroup/systemd 2>/dev/null; then
  if [[ ${XPLORE_SLURM_MOUNT_CGROUP:-0} == 1 ]]; then
    say "mounting a minimal cgroup v1 layout on /sys/fs/cgroup for slurmd"
    mountpoint -q /sys || { mount -t sysfs sysfs /sys && touch "$dir/run/sysfs.ours"; }
    mountpoint -q /sys/fs/cgroup || mount -t tmpfs -o mode=0755 cgroup_root /sys/fs/cgroup
    mkdir -p /sys/fs/cgroup/systemd
    mount -t cgroup -o none,name=systemd systemd /sys/fs/cgroup/systemd ||
      die "cannot mount a cgroup hierarchy on /sys/fs/cgroup/systemd" 3
    touch "$dir/run/cgroup.ours"
  else
    die "no cgroup filesystem at /sys/fs/cgroup (found '${cgroup_fs:-nothing}'): slurmd 22.05 loads its cgroup plugin even without cgroup tracking (XPLORE_SLURM_MOUNT_CGROUP=1 mounts a minimal one)" 3
  fi
fi

# --- slurm.conf ------------------------------------------------------------------------
host=$(hostname -s)
# this machine as slurmd sees it: CPUs, sockets, cores, threads and memory, so the node
# is never drained for a configuration that differs from the hardware
node=$(slurmd -C 2>/dev/null | head -n 1)
[[ $node == NodeName=* ]] || die "slurmd -C cannot describe this machine: $(slurmd -C 2>&1 | head -n 3)" 3
node="NodeName=$host NodeAddr=127.0.0.1 ${node#NodeName=* } State=UNKNOWN"
tmp=$(mktemp)
cat >"$tmp" <<EOF
# written by xplore packaging/slurm-local.sh: a single-node Slurm on this host
ClusterName=xplore-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=10
$node
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
# read from beside slurm.conf; on cgroup v2 without systemd, slurmd goes on without it
printf '# written by xplore packaging/slurm-local.sh\nCgroupPlugin=autodetect\nIgnoreSystemdOnFailure=yes\n' >>"$tmp.cgroup"
cmp -s "$tmp.cgroup" "$dir/cgroup.conf" || cp "$tmp.cgroup" "$dir/cgroup.conf"
rm -f "$tmp.cgroup"
changed=false
if ! cmp -s "$tmp" "$conf"; then
  mv "$tmp" "$conf"
  chmod 0644 "$conf"
  changed=true
else
  rm -f "$tmp"
fi
if [[ ! -e /etc/slurm/slurm.conf || $(readlink /etc/slurm/slurm.conf) == "$conf" ]]; then
  mkdir -p /etc/slurm
  ln -sfn "$conf" /etc/slurm/slurm.conf
else
  say "/etc/slurm/slurm.conf belongs to another configuration: use SLURM_CONF=$conf"
fi
if $changed && { alive "$dir/run/slurmctld.pid" || alive "$dir/run/slurmd.pid"; }; then
  say "configuration changed: restarting slurmctld and slurmd"
  stop_daemon "$dir/run/slurmd.pid"
  stop_daemon "$dir/run/slurmctld.pid"
fi

# --- daemons ---------------------------------------------------------------------------
if ! alive "$dir/run/slurmctld.pid"; then
  say "starting slurmctld"
  slurmctld -f "$conf" >"$dir/log/slurmctld.start" 2>&1 ||
    die "slurmctld did not start: $(cat "$dir/log/slurmctld.start"; tail -n 5 "$dir/log/slurmctld.log" 2>/dev/null)" 4
fi
if ! alive "$dir/run/slurmd.pid"; then
  say "starting slurmd"
  slurmd -f "$conf" >"$dir/log/slurmd.start" 2>&1 ||
    die "slurmd did not start: $(cat "$dir/log/slurmd.start"; tail -n 5 "$dir/log/slurmd.log" 2>/dev/null)" 4
fi

# --- wait for the node -----------------------------------------------------------------
state=
for i in $(seq 1 120); do
  state=$(node_state)
  case $state in
    idle* | mix* | alloc*) break ;;
    drain* | down*)
      # a node that was down when the controller last saw it (an earlier stop) returns
      ((i % 10 == 5)) && scontrol update NodeName="$host" State=RESUME >/dev/null 2>&1 || true
      ;;
  esac
  for d in slurmctld slurmd; do
    if ! alive "$dir/run/$d.pid"; then
      tail -n 8 "$dir/log/$d.log" >&2 2>/dev/null || true
      die "$d exited ($dir/log/$d.log): $(tail -n 1 "$dir/log/$d.log" 2>/dev/null)" 4
    fi
  done
  sleep 0.5
done
case $state in
  idle* | mix* | alloc*) ;;
  *) die "node $host is '${state:-unknown}' after 60 s: $(sinfo -N -l 2>&1 | tail -n 2; scontrol show node "$host" 2>&1 | grep -i reason; tail -n 5 "$dir/log/slurmctld.log")" 4 ;;
esac
say "node $host is $state ($(sinfo -h -o '%c CPUs, %m MB' | head -n 1)); partition debug"
echo "SLURM_CONF=$conf"
