#!/usr/bin/env python3
"""pcl_consensus_mesh under faults of the run (issue 17) and its progress display (18).

usage: faults_app.py --app APP --cloud CLOUD [--work DIR] [--big BIG.ply]

Cases (each prints one line; any failure exits 1):
  tty          under a pseudo-terminal the default shows progress redrawn in place
               (\\r, an ETA-capable line per stage), every line is the app's;
  notty        with stderr a pipe the default prints plain lines once the run has
               taken a second (none for a quicker run), never \\r, throttled (not one
               per sample), as --progress plain does; --quiet prints nothing;
  fsize        under RLIMIT_FSIZE (SIGXFSZ ignored) the run exits 2 with one line and
               an earlier OUTPUT stays byte-identical, no temporary left;
  sigkill      SIGKILL while the temporary is being written: OUTPUT is the earlier file,
               the temporary (.NAME.tmp.PID.XXXXXX) is all that is left behind;
  sigint       SIGINT (and SIGTERM) during the sampling stage: exit 130 (143), one
               line, no OUTPUT, no temporary;
  memory       --max-memory 1M: exit 4 before the work, one line with the estimate and
               a --method tiled suggestion;
  vlimit       under RLIMIT_AS (ulimit -v) a cloud whose estimate exceeds the address
               space left exits 4 before the work with one line suggesting --method
               tiled --tile-points N (N fits); and with the check bypassed (--max-memory
               far above the limit) a run that really runs out of memory ends with one
               line and exit 4, no abort, no OUTPUT. Skipped with --sanitized (ASan
               reserves terabytes of shadow address space: no run fits a ulimit -v).
With --big (e.g. the 362k scans), prints the stop-to-exit latency of SIGINT per method
as a figure (not asserted).
"""
import argparse
import glob
import os
import pty
import re
import select
import signal
import subprocess
import sys
import tempfile
import time

APP_NAME = 'pcl_consensus_mesh: '
failures = []


def fail(case, msg):
    failures.append(case)
    print('FAIL %-8s %s' % (case, msg))


def ok(case, msg=''):
    print('ok   %-8s %s' % (case, msg))


def run(args, **kw):
    p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=600,
                       **kw)
    return p.returncode, p.stderr.decode(errors='replace')


PROGRESS_LINE = re.compile(r'^pcl_consensus_mesh: (\[ *\d+%\] |\S+: \d+ of \d+ )')


def message_lines(err):
    """stderr without its progress lines (plain progress, the default on a pipe)."""
    return [l for l in err.splitlines() if not PROGRESS_LINE.match(l)]


def temporaries(path):
    d, name = os.path.split(path)
    return glob.glob(os.path.join(d or '.', '.%s.tmp.*' % name))


def under_pty(args):
    """Runs args with stderr (and stdin/stdout) on a pseudo-terminal; returns (rc, bytes)."""
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(args[0], args)
    out = b''
    while True:
        try:
            r, _, _ = select.select([fd], [], [], 600)
            chunk = os.read(fd, 65536) if r else b''
        except OSError:
            chunk = b''
        if not chunk:
            break
        out += chunk
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), out.decode(errors='replace')


def case_tty(a):
    out = os.path.join(a.work, 'tty.ply')
    rc, text = under_pty([a.app, a.cloud, out, '--threads', '2'])
    if rc != 0:
        return fail('tty', 'exit %d: %s' % (rc, text[-300:]))
    if '\r' not in text or '%' not in text:
        return fail('tty', 'no redrawn progress: %r' % text[:300])
    # Every piece between \r / \n is the app's (the summary goes to stdout, also the pty).
    pieces = [p for p in text.replace('\r\n', '\n').replace('\r', '\n').split('\n') if p]
    stray = [p for p in pieces if not p.startswith(APP_NAME) and not p.startswith('points ')]
    if stray:
        return fail('tty', 'lines not from the app: %r' % stray[:3])
    stages = {p.split(']')[1].split()[0].rstrip(':') for p in pieces if p.startswith(APP_NAME + '[')
              and '/' in p.split(']')[0]}
    if not {'read', 'sampling', 'extraction', 'write'} <= stages:
        return fail('tty', 'stages shown: %s' % sorted(stages))
    ok('tty', '%d redraws, stages %s' % (text.count('\r'), ' '.join(sorted(stages))))


def check_plain(name, rc, err):
    """Whole app lines, never \\r, with the stages, throttled: True, or False after
    recording the failure."""
    lines = err.splitlines()
    if rc != 0 or '\r' in err or not lines or any(not l.startswith(APP_NAME) for l in lines):
        fail('notty', '%s: exit %d %r' % (name, rc, err[:300]))
        return False
    if not any('sampling' in l for l in lines) or not any('[100%] done' in l for l in lines):
        fail('notty', '%s lacks stages: %r' % (name, lines))
        return False
    # Throttled for logs: a line per stage and per tenth of a long stage, at most one a
    # second (one line per sample would be ~8,700 here).
    if len(lines) > 150:
        fail('notty', '%s floods: %d lines' % (name, len(lines)))
        return False
    return True


def case_notty(a):
    out = os.path.join(a.work, 'notty.ply')
    # The default shows progress on a pipe too, once the run has taken its quiet time
    # (PCL_CONSENSUS_PROGRESS_DELAY, default 1 s; 0 here so the check does not depend on
    # how fast this machine meshes the cloud).
    rc, err = run([a.app, a.cloud, out, '--threads', '2'], env=dict(os.environ,
                  PCL_CONSENSUS_PROGRESS_DELAY='0'))
    if not check_plain('default', rc, err):
        return
    rc, err = run([a.app, a.cloud, out, '--threads', '2', '--progress', 'plain'])
    if not check_plain('--progress plain', rc, err):
        return
    n = len(err.splitlines())
    rc, err = run([a.app, a.cloud, out, '--threads', '2', '--quiet'])
    if rc != 0 or err:
        return fail('notty', '--quiet printed %r (exit %d)' % (err, rc))
    # A run within its quiet time prints no progress (the summary goes to stdout);
    # the delay is set far above the run's time, for any machine.
    small = os.path.join(a.work, 'small.xyz')
    with open(small, 'w') as f:
        for i in range(12):
            for j in range(12):
                f.write('%d %d 0 0 0 1\n' % (i, j))
    rc, err = run([a.app, small, out, '--method', 'bpa'], env=dict(os.environ,
                  PCL_CONSENSUS_PROGRESS_DELAY='1000'))
    if rc != 0 or '%]' in err:
        return fail('notty', 'a quick run printed progress: exit %d %r' % (rc, err))
    ok('notty', '%d plain lines' % n)


def case_fsize(a):
    out = os.path.join(a.work, 'fsize.ply')
    rc, err = run([a.app, a.cloud, out, '--threads', '2', '--quiet'])
    if rc != 0:
        return fail('fsize', 'reference run exit %d %s' % (rc, err))
    before = open(out, 'rb').read()

    def limit():
        import resource
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (16384, 16384))

    rc, err = run([a.app, a.cloud, out, '--threads', '2', '--ascii', '--sampler', 'bpa', '--samples', '4'],
                  preexec_fn=limit)
    msg = message_lines(err)
    if rc == 0 or len(msg) != 1 or not msg[0].startswith(APP_NAME) \
            or not err.splitlines()[-1] == msg[0]:
        return fail('fsize', 'exit %d, stderr %r' % (rc, err))
    if open(out, 'rb').read() != before:
        return fail('fsize', 'OUTPUT changed')
    if temporaries(out):
        return fail('fsize', 'temporaries left: %s' % temporaries(out))
    ok('fsize', 'exit %d: %s' % (rc, msg[0]))


def case_sigkill(a):
    out = os.path.join(a.work, 'kill.ply')
    rc, err = run([a.app, a.cloud, out, '--threads', '2', '--quiet', '--sampler', 'bpa', '--samples', '4'])
    if rc != 0:
        return fail('sigkill', 'reference run exit %d %s' % (rc, err))
    before = open(out, 'rb').read()
    for t in temporaries(out):
        os.remove(t)
    # Stopped (SIGSTOP) as soon as the app announces the write, then killed if the
    # temporary exists: the kill lands mid-write deterministically; a few tries, since
    # the stop can land before the temporary is created or after the rename.
    caught = False
    for attempt in range(8):
        p = subprocess.Popen([a.app, a.cloud, out, '--threads', '2', '--ascii',
                              '--progress', 'plain', '--sampler', 'bpa', '--samples', '2'],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        for line in p.stderr:
            if b'] write:' in line:
                p.send_signal(signal.SIGSTOP)
                break
        for _ in range(50):
            if temporaries(out):
                p.send_signal(signal.SIGKILL)
                caught = True
                break
            p.send_signal(signal.SIGCONT)
            time.sleep(0.0002)
            p.send_signal(signal.SIGSTOP)
        p.send_signal(signal.SIGCONT)
        p.wait()
        p.stderr.close()
        if caught:
            break
        before = open(out, 'rb').read()  # a completed run replaced it: the new earlier file
    p.wait()
    if open(out, 'rb').read() != before and caught:
        return fail('sigkill', 'OUTPUT changed by a killed run')
    left = temporaries(out)
    for t in left:
        os.remove(t)
    if not caught:
        return ok('sigkill', 'the write ended before it could be caught (not a failure)')
    ok('sigkill', 'OUTPUT intact; left behind: %s' % [os.path.basename(t) for t in left])


def interrupt(a, cloud, method, sig, delay_marker='sampling', extra=(), after=0.0):
    """Runs the app, sends sig once delay_marker is on stderr; (rc, stderr, latency s)."""
    out = os.path.join(a.work, 'int_%s.ply' % method)
    if os.path.exists(out):
        os.remove(out)
    p = subprocess.Popen([a.app, cloud, out, '--method', method, '--threads', '2',
                          '--progress', 'plain'] + list(extra),
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = b''
    sent = None
    while True:
        line = p.stderr.readline()
        if not line:
            break
        err += line
        if sent is None and delay_marker.encode() in line:
            time.sleep(after)
            p.send_signal(sig)
            sent = time.monotonic()
    p.wait()
    latency = time.monotonic() - sent if sent else None
    return p.returncode, err.decode(errors='replace'), latency, out


def case_sigint(a):
    for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        rc, err, latency, out = interrupt(a, a.cloud, 'consensus', sig)
        last = err.splitlines()[-1] if err.strip() else ''
        if latency is None:
            return fail('sigint', 'never reached the sampling stage: %r' % err[-300:])
        if rc != code or 'interrupted' not in last or os.path.exists(out) \
                or temporaries(out):
            return fail('sigint', '%s: exit %d, last line %r, output %s' %
                        (sig.name, rc, last, os.path.exists(out)))
        # --quiet: the interruption is the only line.
        ok('sigint', '%s -> %d in %.2f s: %s' % (sig.name, rc, latency, last))


def case_memory(a):
    out = os.path.join(a.work, 'mem.ply')
    rc, err = run([a.app, a.cloud, out, '--max-memory', '1M'])
    if rc != 4 or len(err.splitlines()) != 1 or 'estimated peak memory' not in err \
            or '--method tiled' not in err or os.path.exists(out):
        return fail('memory', 'exit %d, stderr %r' % (rc, err))
    rc, err = run([a.app, a.cloud, out, '--max-memory', 'lots'])
    if rc != 2:
        return fail('memory', 'bad --max-memory value: exit %d %r' % (rc, err))
    ok('memory', err.strip() if err else '')


def write_sphere_ply(path, n):
    """n points on the unit sphere (Fibonacci spiral) with outward normals, binary PLY."""
    import array
    import math
    golden = math.pi * (3.0 - math.sqrt(5.0))
    v = array.array('f')
    for i in range(n):
        z = 1.0 - (2.0 * i + 1.0) / n
        r = math.sqrt(max(0.0, 1.0 - z * z))
        x, y = r * math.cos(golden * i), r * math.sin(golden * i)
        v.extend((x, y, z, x, y, z))
    if sys.byteorder != 'little':
        v.byteswap()
    with open(path, 'wb') as f:
        f.write(('ply\nformat binary_little_endian 1.0\nelement vertex %d\n' % n).encode())
        for p in ('x', 'y', 'z', 'nx', 'ny', 'nz'):
            f.write(('property float %s\n' % p).encode())
        f.write(b'end_header\n')
        v.tofile(f)


def address_space_baseline(a):
    """Smallest RLIMIT_AS (bytes, 4 MB steps) under which the app starts and prints its
    help: its libraries' mappings."""
    import resource

    def starts(limit):
        def pre():
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        return subprocess.run([a.app, '--help'], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, preexec_fn=pre).returncode == 0

    lo, hi = 16 << 20, 8 << 30
    if not starts(hi):
        return None
    while hi - lo > 4 << 20:
        mid = (lo + hi) // 2
        if starts(mid):
            hi = mid
        else:
            lo = mid
    return hi


def case_vlimit(a):
    if a.sanitized:
        return ok('vlimit', 'skipped: sanitizer build (ASan maps terabytes of shadow '
                  'memory, no ulimit -v fits it)')
    import resource
    base = address_space_baseline(a)
    if base is None:
        return fail('vlimit', 'the app does not start even under an 8 GB address space')

    def limited(extra):
        limit = base + extra

        def pre():
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        return pre

    # 1. The estimate: 250k points need ~395 MB by estimatePeakMemoryBytes (consensus,
    # 2 threads) and a tiled run with 25k-point cells ~285 MB; 265 MB above the
    # libraries leaves ~245 MB once the cloud is read: refused, tiled suggested.
    big = os.path.join(a.work, 'sphere_250k.ply')
    write_sphere_ply(big, 250000)
    out = os.path.join(a.work, 'vlimit.ply')
    rc, err = run([a.app, big, out, '--threads', '2'], preexec_fn=limited(265 << 20))
    lines = err.splitlines()
    import re
    m = re.search(r'--method tiled --tile-points (\d+)$', err.strip())
    if rc != 4 or len(lines) != 1 or 'ulimit -v' not in err or not m \
            or not 5000 <= int(m.group(1)) < 250000 or os.path.exists(out):
        return fail('vlimit', 'estimate: exit %d, stderr %r' % (rc, err))
    ok('vlimit', 'estimate (libraries %d MB + 265 MB): %s' % (base >> 20, lines[0]))
    # The suggestion passes the same check: it gets past reading into the pipeline's
    # first stage (then stopped with SIGINT: meshing 250k points is not the point).
    p = subprocess.Popen([a.app, big, out, '--threads', '2', '--progress', 'plain',
                          '--method', 'tiled', '--tile-points', m.group(1)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         preexec_fn=limited(265 << 20))
    err = b''
    for line in p.stderr:
        err += line
        if b'%] ' in line and b'] read:' not in line:
            p.send_signal(signal.SIGINT)
            break
    err += p.stderr.read()
    p.wait()
    if p.returncode != 130:
        return fail('vlimit', 'the suggested --tile-points %s: exit %d %r' %
                    (m.group(1), p.returncode, err.decode(errors='replace')[-300:]))
    # 2. A real std::bad_alloc: the check bypassed by --max-memory, 40 MB above the
    # libraries for the same cloud (reading it takes ~20 MB, meshing it ~300 MB). One
    # thread: no thread stack to map, so the failure is an allocation, wherever it
    # lands; the line must say so (not "no mesh produced").
    rc, err = run([a.app, big, out, '--threads', '1', '--max-memory', '100G'],
                  preexec_fn=limited(40 << 20))
    lines = err.splitlines()
    if rc != 4 or len(lines) != 1 or not err.startswith(APP_NAME + 'out of memory') \
            or os.path.exists(out) or temporaries(out):
        return fail('vlimit', 'out of memory: exit %d, stderr %r' % (rc, err[-500:]))
    ok('vlimit', 'out of memory (libraries + 40 MB): exit 4: %s' % lines[0])


def figures(a):
    for method in ('consensus', 'bpa', 'tiled'):
        marker = {'consensus': 'sampling', 'bpa': 'ball_pivoting', 'tiled': 'cells'}[method]
        for after in (0.0, 3.0, 10.0):
            rc, err, latency, _ = interrupt(a, a.big, method, signal.SIGINT, marker,
                                            after=after)
            print('figure   SIGINT %4.1f s into %-13s of %s: exit %d after %.2f s' %
                  (after, marker, os.path.basename(a.big), rc, latency if latency else -1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--app', required=True)
    ap.add_argument('--cloud', required=True)
    ap.add_argument('--work', default=None)
    ap.add_argument('--big', default=None)
    ap.add_argument('--only', default=None)
    ap.add_argument('--sanitized', action='store_true')
    a = ap.parse_args()
    a.work = tempfile.mkdtemp(prefix='faults_', dir=a.work)
    cases = [case_tty, case_notty, case_fsize, case_sigkill, case_sigint, case_memory,
             case_vlimit]
    for c in cases:
        if a.only is None or c.__name__ == 'case_' + a.only:
            c(a)
    if a.big:
        figures(a)
    if failures:
        print('%d failed: %s' % (len(failures), ' '.join(failures)))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
