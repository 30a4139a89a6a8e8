#!/usr/bin/env python3
"""A qsrmicro bot in plain Python (standard library only): every unit attacks the
nearest visible enemy; with none in sight it attack-moves to its goal region.

It speaks the wire protocol of bridge/PROTOCOL.md: one JSON object per line over TCP.

    qsrmicro serve --map maps/kiting.json --port 7500 --episodes 3 &
    python3 examples/python_bot/bot.py 127.0.0.1:7500 3
"""
import json
import socket
import sys
import time


def connect(host, port, tries=50):
    for _ in range(tries):
        try:
            return socket.create_connection((host, port))
        except OSError:
            time.sleep(0.1)  # the server is not up yet, or between episodes
    raise SystemExit(f"no server at {host}:{port}")


def goal_of(start):
    """The centre of the region `p<me>_goal`, else the map's centre (pixels)."""
    m = start["map"]
    for r in m["regions"]:
        if r["name"] == f"p{start['self_player']}_goal":
            return (r["left"] + r["right"]) // 2, (r["top"] + r["bottom"]) // 2
    return m["width"] // 2, m["height"] // 2


def decide(frame, me, goal):
    own = [u for u in frame["units"] if u["player"] == me]
    enemies = [u for u in frame["units"] if u["player"] != me]
    commands = []
    for u in own:
        if u.get("attacking"):
            continue  # a new order would cancel the shot in its animation
        if enemies:
            e = min(enemies, key=lambda e: ((e["x"] - u["x"]) ** 2 + (e["y"] - u["y"]) ** 2, e["id"]))
            if u.get("order_target") != e["id"]:
                commands.append({"type": "attack", "unit": u["id"], "target": e["id"]})
        elif u.get("order") != "attack_move":
            commands.append({"type": "attack_move", "unit": u["id"], "x": goal[0], "y": goal[1]})
    return commands


def play_episode(host, port):
    """Plays one episode; returns the server's `end` message."""
    with connect(host, port) as sock:
        stream = sock.makefile("rw", encoding="utf-8", newline="\n")

        def send(msg):
            stream.write(json.dumps(msg) + "\n")
            stream.flush()

        send({"type": "hello", "protocol": 2, "name": "python-nearest"})
        start, goal = None, None
        for line in stream:
            if not line.strip():
                continue  # keep-alive
            msg = json.loads(line)
            kind = msg["type"]
            if kind == "start":
                if msg["protocol"] != 2:
                    send({"type": "error", "message": "this bot speaks protocol 2"})
                    raise SystemExit(f"server speaks protocol {msg['protocol']}")
                start, goal = msg, goal_of(msg)
            elif kind == "frame":
                commands = decide(msg, start["self_player"], goal)
                send({"type": "commands", "frame": msg["frame"], "commands": commands})
            elif kind == "end":
                return msg
            elif kind == "error":
                print("server:", msg["message"], file=sys.stderr)
    raise SystemExit("the server closed the connection mid-episode")


def main():
    host, port = sys.argv[1].rsplit(":", 1)
    episodes = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    for i in range(episodes):
        end = play_episode(host, int(port))
        print(json.dumps({"episode": i, "result": end["result"],
                          "kills": end["score"]["kills"], "losses": end["score"]["losses"],
                          "frames": end["frames"]}), flush=True)


if __name__ == "__main__":
    main()
