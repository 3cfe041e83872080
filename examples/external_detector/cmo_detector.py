#!/usr/bin/env python3
"""An external detector for daasim (protocol 1, docs/external_detector.md).

Close-minus-open over a 5x5 structuring element as the paper's CMO pre-filter does it
(Lai, Mejias & Ford 2011: the minimum of a 5-pixel vertical and a 5-pixel horizontal
close-minus-open, borders replicated), then the frame's maximum: declared (one detection, score = the CMO value) when it exceeds the
threshold, otherwise no detection. Reads frames on stdin, answers one line per frame on
stdout; exits quietly at end of input.

  python3 cmo_detector.py [--threshold DN] [--kernel PX]
"""

import argparse
import sys

import cv2
import numpy as np


def read_line(stream):
    line = stream.readline()
    if not line:
        return None  # end of input: daasim is done
    if not line.endswith(b"\n"):
        raise SystemExit("cmo_detector: truncated line from daasim")
    return line.decode("ascii").split()


def read_exact(stream, n):
    data = bytearray()
    while len(data) < n:
        chunk = stream.read(n - len(data))
        if not chunk:
            return None
        data += chunk
    return bytes(data)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threshold", type=float, default=20.0,
                        help="declare when the CMO maximum exceeds this (DN, default 20)")
    parser.add_argument("--kernel", type=int, default=5,
                        help="structuring element side in pixels (odd, default 5)")
    args = parser.parse_args()

    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    hello = read_line(stdin)
    if hello is None:
        return 0
    if len(hello) != 4 or hello[0] != "daasim-detector" or hello[1] != "1":
        sys.stderr.write("cmo_detector: unexpected handshake %r\n" % (hello,))
        return 3
    width, height = int(hello[2]), int(hello[3])
    kernels = [cv2.getStructuringElement(cv2.MORPH_RECT, size)
               for size in ((1, args.kernel), (args.kernel, 1))]

    while True:
        header = read_line(stdin)
        if header is None:
            return 0
        if len(header) != 3 or header[0] != "frame":
            sys.stderr.write("cmo_detector: unexpected frame header %r\n" % (header,))
            return 3
        k = int(header[1])
        pixels = read_exact(stdin, width * height)
        if pixels is None:
            return 0
        image = np.frombuffer(pixels, dtype=np.uint8).reshape(height, width)
        # Closing minus opening: small dark and bright features alike, per direction.
        cmo = None
        for kernel in kernels:
            closed = cv2.morphologyEx(image, cv2.MORPH_CLOSE, kernel,
                                      borderType=cv2.BORDER_REPLICATE)
            opened = cv2.morphologyEx(image, cv2.MORPH_OPEN, kernel,
                                      borderType=cv2.BORDER_REPLICATE)
            one = cv2.subtract(closed, opened)
            cmo = one if cmo is None else cv2.min(cmo, one)
        _, peak, _, (x, y) = cv2.minMaxLoc(cmo)
        if peak > args.threshold:
            answer = "%d 1 %d %d %g\n" % (k, x, y, peak)
        else:
            answer = "%d 0\n" % k
        try:
            stdout.write(answer.encode("ascii"))
            stdout.flush()
        except BrokenPipeError:
            return 0


if __name__ == "__main__":
    sys.exit(main())
