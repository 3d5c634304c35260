# ViSP's real cube sequence (Debian's visp-images-data, installed by scripts/install-deps.sh; ViSP's data,
# GPL-2, read in place): 80 real frames, 384 x 288, of a cube whose face carries twelve white dots on a black
# square amid clutter. `uvs replay` tracks the twelve dots with vpDot2 from these start pixels (frame 0), the
# identities kept. The camera's calibration is not published with the sequence: a pinhole of 600 px focal
# length stands in (the detection does not use it; the ideal pixels it writes are the same pixels).
name: cube
description: ViSP's real cube sequence (visp-images-data), 80 frames of twelve white dots on a black square amid clutter
frames: /usr/share/visp-images-data/ViSP-images/cube/image.%04d.pgm
camera: {px: 600, py: 600, u0: 192, v0: 144, xi: 0, width: 384, height: 288}
detector: dots
start_pixels: [[193.0, 86.7], [208.5, 85.5], [224.3, 84.5], [239.7, 83.5], [241.0, 98.3], [242.2, 113.4],
               [243.5, 128.5], [227.6, 129.5], [212.0, 130.7], [196.3, 131.8], [195.3, 116.8], [194.0, 101.7]]
