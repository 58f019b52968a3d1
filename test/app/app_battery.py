#!/usr/bin/env python3
"""pcl_consensus_mesh robustness (issue 8), run by ctest.

usage: app_battery.py battery|data|determinism --app APP --data DIR --checker MESHCHECK [--work DIR]

battery      writes bad inputs into a temp dir and runs the app on each (and on bad
             parameters): the exit code must be one the case allows (0, 2, 3 or 4; never a
             signal or a timeout), a failure prints exactly one line on stderr, and a
             success writes a mesh that meshcheck.py finds manifold (0 non-manifold edges
             and vertices) with 0 orientation conflicts.
data         the battery's case on the shared data (the organized Kinect frame).
determinism  the same small cloud and options give byte-identical OUTPUT over repeated
             runs and --threads 1, 2, 4, for every method and sampler of the app.

Prints "SKIPPED: ..." (ctest's SKIP_REGULAR_EXPRESSION) when the checker is absent, and in
mode data when the shared data is absent; a case left out under --sanitized is listed as not
run.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

TIMEOUT = 120  # seconds per run: far above any case, so only a hang reaches it


def sphere(n, radius=1.0, seed=1):
    """n points on a sphere (Fibonacci spiral, jittered), outward unit normals."""
    rng = np.random.default_rng(seed)
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    p = np.c_[r * np.cos(phi), r * np.sin(phi), z]
    p += rng.uniform(-0.2, 0.2, p.shape) * np.sqrt(4 * np.pi / n)
    p /= np.linalg.norm(p, axis=1)[:, None]
    return p * radius, p.copy()


def patch(spacing=0.05, size=1.0, seed=3):
    """Flat jittered grid in z = 0, normals +z."""
    rng = np.random.default_rng(seed)
    g = np.arange(0.0, size + 1e-9, spacing)
    x, y = np.meshgrid(g, g)
    p = np.c_[x.ravel(), y.ravel(), np.zeros(x.size)]
    p[:, :2] += rng.uniform(-0.15, 0.15, (len(p), 2)) * spacing
    return p, np.tile([0.0, 0.0, 1.0], (len(p), 1))


def write_xyz(path, pts, nrm=None):
    cols = pts if nrm is None else np.c_[pts, nrm]
    with open(path, 'w') as f:
        for row in cols:
            f.write(' '.join(repr(float(v)) for v in row) + '\n')


def ply_header(n, fmt='binary_little_endian', normals=True):
    props = ['x', 'y', 'z'] + (['nx', 'ny', 'nz'] if normals else [])
    return ('ply\nformat %s 1.0\nelement vertex %d\n' % (fmt, n)
            + ''.join('property float %s\n' % p for p in props) + 'end_header\n').encode()


def write_ply(path, pts, nrm):
    with open(path, 'wb') as f:
        f.write(ply_header(len(pts)))
        f.write(np.c_[pts, nrm].astype('<f4').tobytes())


def pcd_header(n, data='binary'):
    return ('# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n'
            'WIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n'
            % (n, n, data)).encode()


class Runner:
    def __init__(self, args, work):
        self.app, self.checker, self.work = args.app, args.checker, work
        self.failures, self.ran, self.skipped = [], 0, []
        self.sanitized = args.sanitized

    def run(self, name, inp, allowed, *opts, out='o.ply'):
        """Runs the app on \a inp; checks exit code, messages and mesh. Returns rc."""
        out_path = out if os.path.isabs(out) else os.path.join(self.work, name + '_' + out)
        out_path = out_path.replace(' ', '_')
        rc, err, cmd = self.launch(name, inp, out_path, opts)
        if rc is None or rc < 0 or rc >= 128 or rc not in allowed:
            if rc is not None and (rc < 0 or rc >= 128):
                self.fail(name, 'killed by a signal (rc %d)\n%s' % (rc, err[-2000:]), cmd)
            elif rc is not None:
                self.fail(name, 'exit %d, expected one of %s; stderr: %s'
                          % (rc, allowed, err), cmd)
            return rc
        # Everything on stderr is the app's own (no raw library output).
        stray = [l for l in err.splitlines() if not l.startswith('pcl_consensus_mesh: ')]
        if stray:
            self.fail(name, 'stderr lines not from the app: %s' % stray[:3], cmd)
        if rc != 0:
            if os.path.exists(out_path):
                self.fail(name, 'exit %d but OUTPUT was written' % rc, cmd)
            # The error itself is one line (--quiet drops the notes).
            qrc, qerr, qcmd = self.launch(name, inp, out_path, opts + ('--quiet',))
            if qrc != rc or qerr.count('\n') != 1 or not qerr.endswith('\n'):
                self.fail(name, '--quiet: exit %s, expected %d with a one-line message, '
                          'got:\n%s' % (qrc, rc, qerr), qcmd)
        else:
            self.check_mesh(name, out_path, cmd)
        print('%-36s exit %d %s' % (name, rc, err.strip().splitlines()[-1][:110]
                                    if rc and err.strip() else ''))
        return rc

    def launch(self, name, inp, out_path, opts):
        """One run of the app: (exit code or None on a timeout, stderr, command)."""
        if os.path.exists(out_path):
            os.remove(out_path)
        cmd = [self.app, inp, out_path] + list(opts)
        if self.sanitized and '--denoise' not in opts:
            # --denoise auto may run PCL's MLS, whose prebuilt allocator and a sanitized
            # Eigen's differ (the skipped MLS cases); the Release battery runs auto.
            cmd += ['--denoise', 'none']
        self.ran += 1
        try:
            p = subprocess.run(cmd, capture_output=True, timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            self.fail(name, 'no exit within %d s (hang?)' % TIMEOUT, cmd)
            return None, '', cmd
        return p.returncode, p.stderr.decode(errors='replace'), cmd

    def check_mesh(self, name, mesh, cmd):
        p = subprocess.run([sys.executable, self.checker, mesh], capture_output=True,
                           timeout=TIMEOUT)
        try:
            r = json.loads(p.stdout.decode())
        except ValueError:
            self.fail(name, 'meshcheck failed: %s' % p.stderr.decode(), cmd)
            return
        bad = {k: r.get(k, 0) for k in ('nonmanifold_edges', 'nonmanifold_vertices',
                                         'same_direction_halfedge_pairs',
                                         'degenerate_faces', 'duplicate_faces')}
        if 'error' in r or any(bad.values()) or r.get('faces', 0) < 1:
            self.fail(name, 'invalid mesh: %s' % r, cmd)

    def fail(self, name, why, cmd):
        self.failures.append('%s: %s\n  %s' % (name, why, ' '.join(cmd)))
        print('FAIL %s: %s' % (name, why))

    def skip(self, why):
        # Not "SKIPPED:": that would make ctest skip the whole battery.
        self.skipped.append(why)
        print('not run: ' + why)


def battery(r, data):
    w = r.work
    f = lambda name: os.path.join(w, name)
    sp, sn = sphere(1500)
    pp, pn = patch()
    ok = (0,)
    # -- unreadable files
    for ext in ('ply', 'pcd', 'xyz', 'obj', 'off'):
        open(f('empty.' + ext), 'wb').close()
        r.run('empty .' + ext, f('empty.' + ext), (3,))
        rng = np.random.default_rng(len(ext))
        with open(f('random.' + ext), 'wb') as h:
            h.write(rng.integers(0, 256, 3000, dtype=np.uint8).tobytes())
        r.run('random bytes .' + ext, f('random.' + ext), (3,))
    with open(f('header_only.ply'), 'wb') as h:
        h.write(ply_header(1500))
    r.run('header-only PLY', f('header_only.ply'), (3,))
    write_ply(f('full.ply'), sp, sn)
    data_ply = open(f('full.ply'), 'rb').read()
    with open(f('truncated.ply'), 'wb') as h:
        h.write(data_ply[:len(data_ply) // 2])
    r.run('truncated binary PLY', f('truncated.ply'), (3,))
    with open(f('truncated_header.ply'), 'wb') as h:
        h.write(data_ply[:40])
    r.run('PLY cut inside the header', f('truncated_header.ply'), (3,))
    with open(f('truncated.pcd'), 'wb') as h:
        h.write(pcd_header(1500) + sp.astype('<f4').tobytes()[:1500 * 6])
    r.run('truncated binary PCD', f('truncated.pcd'), (3,))
    with open(f('truncated_ascii.pcd'), 'wb') as h:
        h.write(pcd_header(1500, 'ascii') + b'0 0 0\n1 0 0\n0 1')
    r.run('truncated ASCII PCD', f('truncated_ascii.pcd'), (3,))
    # -- tiny and degenerate clouds
    for n in (1, 2):
        write_xyz(f('%d.xyz' % n), sp[:n], sn[:n])
        r.run('%d point(s)' % n, f('%d.xyz' % n), (3,))
    write_xyz(f('3.xyz'), np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.]]),
              np.tile([0, 0, 1.], (3, 1)))
    r.run('3 points', f('3.xyz'), (0, 4))
    r.run('3 points, no normals', f('3.xyz'), (0, 3, 4), '--normals', 'estimate')
    line = np.c_[np.linspace(0, 1, 80), np.zeros(80), np.zeros(80)]
    write_xyz(f('collinear.xyz'), line)
    r.run('collinear', f('collinear.xyz'), (3, 4))
    write_xyz(f('collinear_n.xyz'), line, np.tile([0, 0, 1.], (80, 1)))
    r.run('collinear, with normals', f('collinear_n.xyz'), (4,))
    write_xyz(f('flat.xyz'), pp, pn)
    r.run('coplanar patch', f('flat.xyz'), ok)
    write_xyz(f('flat_nonormals.xyz'), pp)
    r.run('coplanar patch, no normals', f('flat_nonormals.xyz'), ok)
    write_xyz(f('dup.xyz'), np.repeat(pp, 2, axis=0), np.repeat(pn, 2, axis=0))
    r.run('exact duplicates', f('dup.xyz'), ok)
    write_xyz(f('dup_nonormals.xyz'), np.repeat(pp, 2, axis=0))
    r.run('exact duplicates, no normals', f('dup_nonormals.xyz'), ok)
    write_xyz(f('same.xyz'), np.tile([0.5, 0.5, 0.5], (40, 1)))
    r.run('40 copies of one point', f('same.xyz'), (3, 4))
    near = np.repeat(pp * 1e-6, 2, axis=0)
    near[1::2, 0] += 1e-12
    write_xyz(f('near_dup.xyz'), near, np.repeat(pn, 2, axis=0))
    r.run('near duplicates 1e-12 apart', f('near_dup.xyz'), ok)
    write_xyz(f('near_dup_nonormals.xyz'), near)
    r.run('near duplicates, no normals', f('near_dup_nonormals.xyz'), ok)
    # -- bad values
    with open(f('nan_inf.xyz'), 'w') as h:
        for i, (p, n) in enumerate(zip(sp, sn)):
            vals = list(p) + list(n)
            if i % 7 == 0:
                vals[0] = 'nan'
            elif i % 11 == 0:
                vals[1] = '-inf' if i % 2 else 'inf'
            h.write(' '.join(str(v) for v in vals) + '\n')
    r.run('NaN and Inf coordinates', f('nan_inf.xyz'), ok)
    write_xyz(f('nonormals.xyz'), sp)
    r.run('missing normals', f('nonormals.xyz'), ok)
    r.run('missing normals, --normals keep', f('nonormals.xyz'), (3,), '--normals', 'keep')
    write_xyz(f('zero_n.xyz'), sp, np.zeros_like(sn))
    r.run('zero-length normals', f('zero_n.xyz'), ok)
    r.run('zero-length normals, keep', f('zero_n.xyz'), (3,), '--normals', 'keep')
    flip = sn.copy()
    flip[np.random.default_rng(5).random(len(flip)) < 0.5] *= -1
    write_xyz(f('flipped.xyz'), sp, flip)
    r.run('half the normals flipped', f('flipped.xyz'), (0, 4))
    r.run('half flipped, re-estimated', f('flipped.xyz'), ok, '--normals', 'estimate')
    # -- scales and layouts
    write_xyz(f('big.xyz'), pp * 1e6, pn)
    r.run('coordinates ~1e6', f('big.xyz'), ok)
    write_xyz(f('far.xyz'), pp * 100 + 1e6, pn)
    r.run('patch at 1e6, spacing 5', f('far.xyz'), ok)
    write_xyz(f('tiny.xyz'), pp * 1e-6, pn)
    r.run('coordinates ~1e-6', f('tiny.xyz'), ok)
    write_xyz(f('tiny_nonormals.xyz'), pp * 1e-6)
    r.run('coordinates ~1e-6, no normals', f('tiny_nonormals.xyz'), ok)
    write_xyz(f('clusters.xyz'), np.r_[sp, sp + 1e4], np.r_[sn, sn])
    r.run('two far-apart clusters', f('clusters.xyz'), ok)
    r.run('two clusters, tiled', f('clusters.xyz'), ok, '--method', 'tiled',
          '--tile-points', '500', '--sampler', 'bpa', '--samples', '3')
    write_xyz(f('outlier.xyz'), np.r_[sp, [[1e5, -1e5, 1e5]]], np.r_[sn, [[0, 0, 1]]])
    r.run('one far outlier', f('outlier.xyz'), ok)
    write_xyz(f('outlier_nonormals.xyz'), np.r_[sp, [[1e5, -1e5, 1e5]]])
    r.run('one far outlier, no normals', f('outlier_nonormals.xyz'), ok)
    # (The organized Kinect frame of the shared data: mode "data", its own ctest entry.)
    # -- parameters (a good input, bad values)
    good = f('flat.xyz')
    for opt, vals in (('--radii', ['-1', '0', 'nan', 'inf', '-inf', '1e400', '0.1,-2']),
                      ('--samples', ['-1', '0', 'nan', '1e3', '5000', '99999999999999999999']),
                      ('--k', ['-1', '0', '2', 'nan', '100001', '18446744073709551617']),
                      ('--threads', ['-1', 'nan', '4097', '4294967296']),
                      ('--normal-k', ['0', '-5', '1001']),
                      ('--min-votes', ['0', '-1', '1e9']),
                      ('--mls-radius', ['0', '-1', 'nan'])):
        for v in vals:
            extra = []
            if opt == '--k':
                extra = ['--sampler', 'tsd']
            if opt == '--mls-radius':
                extra = ['--denoise', 'mls']
            if opt == '--normal-k':
                extra = ['--normals', 'estimate']
            r.run('%s %s' % (opt, v), good, (2,), opt, v, *extra)
    r.run('--tile-points 0', good, (2,), '--method', 'tiled', '--tile-points', '0')
    r.run('--threads 0 (all cores)', good, ok, '--threads', '0')
    r.run('--radii 1e30 (absurd)', good, (0, 4), '--method', 'bpa', '--radii', '1e30')
    r.run('--radii 1e-30 (absurd)', good, (4,), '--sampler', 'bpa', '--radii', '1e-30')
    r.run('--samples 1000 (the maximum)', f('3.xyz'), (0, 4), '--sampler', 'bpa',
          '--samples', '1000')
    r.run('--k 100000 (the maximum)', good, ok, '--sampler', 'tsd', '--k', '100000')
    r.run('--min-votes 1000000', good, (4,), '--min-votes', '1000000')
    if r.sanitized:
        # PCL's prebuilt MLS frees Eigen-aligned memory the sanitized Eigen allocated
        # differently (the GP3 tests skip for the same reason).
        r.skip('--denoise mls cases: prebuilt PCL MLS and sanitized Eigen allocators differ')
    else:
        r.run('--mls-radius 1e30', good, (0, 3, 4), '--denoise', 'mls', '--mls-radius',
              '1e30')
        r.run('--mls-radius 1e-30', good, ok, '--denoise', 'mls', '--mls-radius', '1e-30')
    r.run('OUTPUT in a missing directory', good, (2,), out=f('missing/dir/o.ply'))
    r.run('--report in a missing directory', good, (2,), '--report',
          f('missing/r.json'))
    r.run('missing INPUT', f('does_not_exist.ply'), (3,))


def data_cases(r, data):
    """The battery's case on the shared data: its own ctest entry (app_battery_data), so a
    missing data folder shows as Skipped there instead of a quiet "not run" here."""
    ok = (0,)
    kinect = os.path.join(data, 'office1_kinect_organized.pcd')
    r.run('organized Kinect frame', kinect, ok, '--method', 'bpa', '--radii', '0.02')


def determinism(r):
    """Byte-identical OUTPUT for runs 1, 1 again, 2 and 4 threads, per method."""
    p, n = sphere(1200, seed=9)
    inp = os.path.join(r.work, 'sphere.xyz')
    write_xyz(inp, p, n)
    nonormals = os.path.join(r.work, 'sphere_nonormals.xyz')
    write_xyz(nonormals, p)
    methods = [
        ('consensus-bpa', inp, ['--sampler', 'bpa', '--samples', '4']),
        ('consensus-tsd', inp, ['--sampler', 'tsd', '--k', '40']),
        ('consensus-both', inp, ['--sampler', 'both', '--samples', '3', '--k', '30']),
        ('consensus-gp3', inp, ['--sampler', 'gp3']),
        ('bpa', inp, ['--method', 'bpa']),
        ('tiled', inp, ['--method', 'tiled', '--tile-points', '300']),
        ('tiled-bpa', inp, ['--method', 'tiled', '--tile-points', '300', '--sampler', 'bpa',
                            '--samples', '3']),
        ('estimated-normals', nonormals, []),
    ]
    if r.sanitized:  # the allocator mismatch of the GP3 tests (prebuilt PCL, sanitized Eigen)
        r.skip('consensus-gp3: prebuilt PCL GP3 and sanitized Eigen allocators differ')
        methods = [m for m in methods if m[0] != 'consensus-gp3']
    for name, src, opts in methods:
        outs = []
        for label, threads in (('t1', 1), ('t1again', 1), ('t2', 2), ('t4', 4)):
            out = os.path.join(r.work, '%s_%s.ply' % (name, label))
            if r.run('%s --threads %d' % (name, threads), src, (0,), *opts, '--threads',
                     str(threads), out=out) != 0:
                break
            outs.append((label, out))
        first = open(outs[0][1], 'rb').read() if outs else b''
        for label, out in outs[1:]:
            if open(out, 'rb').read() != first:
                r.fail(name, '%s differs from t1 (not deterministic)' % label, [out])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('mode', choices=['battery', 'data', 'determinism'])
    ap.add_argument('--app', required=True)
    ap.add_argument('--data', default='')
    ap.add_argument('--checker', required=True)
    ap.add_argument('--work', default=None)
    ap.add_argument('--sanitized', action='store_true',
                    help='the app is built with ASan: leave out what cannot run there')
    args = ap.parse_args()
    if not os.path.exists(args.checker):
        print('SKIPPED: mesh checker not found at %s' % args.checker)
        return 0
    if args.mode == 'data' and args.sanitized:
        # 254k points take minutes under ASan; the library battery meshes a subsample.
        print('SKIPPED: organized Kinect frame: too slow under the sanitizers')
        return 0
    if args.mode == 'data' and not os.path.exists(
            os.path.join(args.data, 'office1_kinect_organized.pcd')):
        print('SKIPPED: shared data not found at %s' % args.data)
        return 0
    work = tempfile.mkdtemp(prefix='pcl_consensus_%s_' % args.mode, dir=args.work)
    r = Runner(args, work)
    try:
        if args.mode == 'battery':
            battery(r, args.data)
        elif args.mode == 'data':
            data_cases(r, args.data)
        else:
            determinism(r)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print('%d runs, %d failures, %d skipped' % (r.ran, len(r.failures), len(r.skipped)))
    for fl in r.failures:
        print('FAILED ' + fl)
    return 1 if r.failures else 0


if __name__ == '__main__':
    sys.exit(main())
