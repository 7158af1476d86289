"""tev= (docs/DESIGN.md section 19): the render streamed to a stand-in for tev on localhost, the
packets decoded as tev reads them, and what it would show equal to the Render's image."""
import logging
import socket
import struct
import threading

import numpy as np
import pytest

import mrcs
from conftest import CORNELL, SMALL


class Listener:
    """A loopback TCP server that keeps every byte of one client until it closes."""

    def __init__(self):
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port = self.server.getsockname()[1]
        self.data = bytearray()
        self.thread = threading.Thread(target=self._serve)
        self.thread.start()

    def _serve(self):
        client, _ = self.server.accept()
        with client:
            while chunk := client.recv(1 << 16):
                self.data += chunk
        self.server.close()

    def packets(self):
        self.thread.join(timeout=60)
        out, at = [], 0
        while at < len(self.data):
            (size,) = struct.unpack_from("<I", self.data, at)
            out.append(bytes(self.data[at + 4 : at + size]))
            at += size
        assert at == len(self.data)
        return out


def strings(packet, at, count):
    names = []
    for _ in range(count):
        end = packet.index(b"\0", at)
        names.append(packet[at:end].decode())
        at = end + 1
    return names, at


def shown(packets):
    """What tev shows after the stream: channel name -> H x W array."""
    image, size = {}, None
    for p in packets:
        if p[0] == 4:  # CreateImage: focus, name, width, height, channel count, names
            name, at = strings(p, 2, 1)
            width, height, n = struct.unpack_from("<iii", p, at)
            channels, _ = strings(p, at + 12, n)
            size = (height, width)
            image = {c: np.zeros(size, np.float32) for c in channels}
        elif p[0] == 6:  # UpdateImageV3: focus, name, channel count, names, x, y, w, h, offsets, strides, floats
            _, at = strings(p, 2, 1)
            (n,) = struct.unpack_from("<i", p, at)
            channels, at = strings(p, at + 4, n)
            x, y, w, h = struct.unpack_from("<iiii", p, at)
            offsets = struct.unpack_from(f"<{n}q", p, at + 16)
            strides = struct.unpack_from(f"<{n}q", p, at + 16 + 8 * n)
            data = np.frombuffer(p, "<f4", offset=at + 16 + 16 * n)
            for c, offset, stride in zip(channels, offsets, strides):
                image[c][y : y + h, x : x + w] = data[offset :: stride][: w * h].reshape(h, w)
    return image, size


def test_a_render_with_tev_streams_its_image_and_layers():
    listener = Listener()
    r = mrcs.render(CORNELL, method="mrcs", rows=20, columns=60, aovs=True, tev=str(listener.port), **SMALL)
    packets = listener.packets()
    assert packets[0][0] == 4 and strings(packets[0], 2, 1)[0] == ["cornell_box.gltf"]  # no output: the scene's name
    image, size = shown(packets)
    assert size == (48, 48)
    assert np.array_equal(np.dstack([image[c] for c in "RGB"]), r.image)
    assert np.array_equal(np.dstack([image["emission." + c] for c in "RGB"]), r.emission)
    assert np.array_equal(image["depth.Z"], r.aovs["depth"])
    assert r.report["parameters"].get("tev") is None  # it changes nothing of the image


def test_no_tev_listening_is_a_warning_not_an_error(caplog):
    caplog.set_level(logging.WARNING, logger="mrcs")
    with socket.create_server(("127.0.0.1", 0)) as taken:
        port = taken.getsockname()[1]
    r = mrcs.render(CORNELL, tev=f"127.0.0.1:{port}", width=16, area_samples=4, hemicube=[4], progress=False)
    assert r.image.mean() > 0
    warnings = [m.getMessage() for m in caplog.records if m.name == "mrcs" and m.levelno == logging.WARNING]
    assert len(warnings) == 1 and "cannot connect to tev" in warnings[0]


def test_a_bad_address_is_refused_as_the_command_line_refuses_it():
    with pytest.raises(mrcs.Error, match="--tev: 'host:0': the port must be"):
        mrcs.render(CORNELL, tev="host:0", width=8)
