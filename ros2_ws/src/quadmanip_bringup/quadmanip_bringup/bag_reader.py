"""Read a recorded bag back into a :class:`TimeSeries` (and count its messages).

States, setpoints, commands and controller statuses are joined on their
``step``; a state re-sent by the lockstep simulator is kept once.
"""

from __future__ import annotations

import collections
import os
from typing import Dict, Tuple

import numpy as np
from rosbags.rosbag2 import Reader

from quadmanip_common.protocol import time_ns_from_stamp

from quadmanip_bringup.bag_types import quadmanip_typestore
from quadmanip_bringup.time_series import COLUMNS, STATE_FIELDS, TimeSeries


class BagError(RuntimeError):
    pass


def read_bag(bag_dir: str) -> Tuple[TimeSeries, Dict[str, int], Dict[str, str]]:
    """(time series, messages per topic, topic -> type) of the bag at ``bag_dir``."""
    if not os.path.isfile(os.path.join(bag_dir, "metadata.yaml")):
        raise BagError(f"{bag_dir}: not a rosbag2 bag (no metadata.yaml)")
    typestore = quadmanip_typestore()
    states, setpoints, commands, statuses = {}, {}, {}, {}
    counts: Dict[str, int] = collections.Counter()
    types: Dict[str, str] = {}
    by_kind = {"quadmanip_msgs/msg/State": states, "quadmanip_msgs/msg/Setpoint": setpoints,
               "quadmanip_msgs/msg/ActuatorCommand": commands, "quadmanip_msgs/msg/ControllerStatus": statuses}
    with Reader(bag_dir) as reader:
        for connection in reader.connections:
            types[connection.topic] = connection.msgtype
        for connection, _timestamp, raw in reader.messages():
            counts[connection.topic] += 1
            table = by_kind.get(connection.msgtype)
            if table is None:
                continue
            msg = typestore.deserialize_cdr(raw, connection.msgtype)
            table.setdefault(int(msg.step), msg)  # the first copy of a re-sent state
    steps = sorted(states)
    columns = {name: np.full((len(steps), width), np.nan) for name, width in COLUMNS.items()}
    for row, step in enumerate(steps):
        state = states[step]
        columns["step"][row] = step
        columns["t"][row] = time_ns_from_stamp(state.header.stamp.sec, state.header.stamp.nanosec) / 1e9
        for name in STATE_FIELDS:
            columns[name][row] = getattr(state, name)
        columns["payload_mass"][row] = state.payload_mass
        if step in setpoints:
            columns["reference_position"][row] = setpoints[step].position
            columns["reference_velocity"][row] = setpoints[step].velocity
        if step in commands:
            columns["command_rotor_speeds"][row] = commands[step].rotor_speeds
            columns["command_joint_torques"][row] = commands[step].joint_torques
        if step in statuses:
            columns["mixer_saturated"][row] = float(statuses[step].mixer_saturated)
    return TimeSeries(columns=columns), dict(counts), types
