"""Make a fake camera for Chromium (--use-file-for-fake-video-capture) from a still picture.

Usage: make_camera.py PICTURE OUT.y4m [SECONDS [BRIGHTNESS]]

Writes an uncompressed 4:2:0 y4m at 30 frames a second, 640x480, the picture scaled to fit and
its brightness scaled by BRIGHTNESS (default 1; 0.1 makes a room with the light off).
A test-data tool: the browser tests play real photos through the real MediaPipe pipeline.
"""
import sys

from PIL import Image

WIDTH, HEIGHT, FPS = 640, 480, 30


def main():
    picture, out = sys.argv[1], sys.argv[2]
    seconds = float(sys.argv[3]) if len(sys.argv) > 3 else 4.0
    brightness = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
    image = Image.open(picture).convert("RGB").resize((WIDTH, HEIGHT))
    image = image.point(lambda v: int(v * brightness))
    y, cb, cr = image.convert("YCbCr").split()
    cb = cb.resize((WIDTH // 2, HEIGHT // 2))
    cr = cr.resize((WIDTH // 2, HEIGHT // 2))
    frame = b"FRAME\n" + y.tobytes() + cb.tobytes() + cr.tobytes()
    with open(out, "wb") as f:
        f.write(f"YUV4MPEG2 W{WIDTH} H{HEIGHT} F{FPS}:1 Ip A1:1 C420jpeg\n".encode())
        for _ in range(int(seconds * FPS)):
            f.write(frame)


if __name__ == "__main__":
    main()
