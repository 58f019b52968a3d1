#!/usr/bin/python3
"""Writes N offset copies of a binary PLY cloud of x y z nx ny nz floats (a bigger cloud
with the same local structure, for the tiled scale runs; docs/notes/tiled-default.md).

usage: tile_copies.py IN.ply OUT.ply [COPIES=3]
Copies are shifted along x by 1.5 x the cloud's x extent, so they do not touch.
"""
import sys

import numpy as np


def main():
    src, dst = sys.argv[1], sys.argv[2]
    copies = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    data = open(src, 'rb').read()
    end = data.index(b'end_header\n') + len(b'end_header\n')
    header = data[:end].decode('ascii').splitlines()
    if 'format binary_little_endian 1.0' not in header:
        sys.exit('need a binary little-endian PLY')
    props = [h.split()[-1] for h in header if h.startswith('property')]
    if props != ['x', 'y', 'z', 'nx', 'ny', 'nz'] or any(
            h.startswith('property') and h.split()[1] != 'float' for h in header):
        sys.exit('need float x y z nx ny nz only')
    n = int([h for h in header if h.startswith('element vertex')][0].split()[-1])
    pts = np.frombuffer(data, dtype='<f4', count=6 * n, offset=end).reshape(n, 6)
    shift = 1.5 * float(pts[:, 0].max() - pts[:, 0].min())
    out = []
    for c in range(copies):
        p = pts.copy()
        p[:, 0] += c * shift
        out.append(p)
    out = np.concatenate(out)
    head = '\n'.join(['ply', 'format binary_little_endian 1.0',
                      'element vertex %d' % len(out)]
                     + ['property float %s' % a for a in props] + ['end_header']) + '\n'
    with open(dst, 'wb') as f:
        f.write(head.encode('ascii'))
        f.write(out.astype('<f4').tobytes())
    print('%s: %d points (%d copies)' % (dst, len(out), copies))


if __name__ == '__main__':
    main()
