"""rclpy message classes by their 'package/msg/Type' names, as bags and the graph spell them."""
from __future__ import annotations

import importlib


def message_class(msgtype: str):
    """The rclpy message class of 'pkg/msg/Type'; ValueError naming the type if it is not installed."""
    try:
        package, kind, name = msgtype.split('/')
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ValueError, ImportError, AttributeError) as exc:
        raise ValueError(f'message type {msgtype!r} is not installed here') from exc
