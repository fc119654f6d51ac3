"""The far end of the slcan test: python-can's slcan interface on one end of a null-modem pty.

Usage: slcan_peer.py DEVICE N_RECEIVE [FRAME ...]   (frames as candump's ID#DATA or ID#R<dlc>)

While the host under test opens its channel this script answers its commands as an adapter
does (CR for each), then hands the port to python-can, sends the given frames, and prints each
frame python-can receives as one JSON line.
"""
import json
import sys

import can
import serial


def say(**obj):
    print(json.dumps(obj), flush=True)


def main():
    device, n_receive, sends = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    raw = serial.Serial(device, 115200, timeout=5)
    say(listening=True)
    commands, line = [], b""
    while len(commands) < 3:  # "C", "Sn", "O"
        c = raw.read(1)
        if not c:
            say(error="the host sent no slcan commands", commands=commands)
            return 1
        if c == b"\r":
            commands.append(line.decode())
            line = b""
            raw.write(b"\r")
            raw.flush()
        else:
            line += c
    say(commands=commands)

    bus = can.interface.Bus(interface="slcan", channel=device, sleep_after_open=0)
    say(ready=True)
    for spec in sends:
        ident, data = spec.split("#")
        ext = len(ident) == 8
        if data.startswith("R"):
            msg = can.Message(arbitration_id=int(ident, 16), is_extended_id=ext, is_remote_frame=True,
                              dlc=int(data[1:] or 0))
        else:
            msg = can.Message(arbitration_id=int(ident, 16), is_extended_id=ext, data=bytes.fromhex(data))
        bus.send(msg)
    for _ in range(n_receive):
        m = bus.recv(timeout=5)
        if m is None:
            say(error="timeout waiting for a frame from the host")
            break
        say(id=m.arbitration_id, ext=m.is_extended_id, rtr=m.is_remote_frame, dlc=m.dlc, data=m.data.hex())
    bus.shutdown()
    raw.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
