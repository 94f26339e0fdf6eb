"""When each message of a replay is due: bag time scaled by the rate factor, from a start offset."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Pacing:
    """When each message of a bag is due, at a rate, from the first one played."""
    first: int           # ns, bag time of the first message played
    rate: float = 1.0    # 2.0 plays twice as fast

    def __post_init__(self):
        if not self.rate > 0.0:
            raise ValueError(f'rate must be > 0, not {self.rate}')

    def due(self, timestamp: int) -> float:
        """Seconds after the replay started at which the message recorded at timestamp (ns) is due."""
        return (timestamp - self.first) * 1e-9 / self.rate

    def bag_time(self, elapsed: float) -> int:
        """The bag time (ns) that `elapsed` seconds of replay correspond to: what /clock says between messages."""
        return self.first + int(elapsed * self.rate * 1e9)
