"""Reading and writing rosbag2 bags (mcap or sqlite3) through rosbags, as `ros2 bag` on Jazzy writes them: CDR
messages, metadata version 9. Every way a bag can be broken (no metadata.yaml, unreadable metadata, a missing or
truncated storage file, a topic of a type Jazzy does not know) becomes a BagError that names the bag and the fault;
reading never modifies the bag. Topic names are fully qualified ('/ardrone/imu'), as rosbag2 stores them; a name
given without its leading slash means the same topic."""
from __future__ import annotations

import struct
from dataclasses import dataclass
from io import BytesIO
from pathlib import Path
from typing import Iterable, Iterator

import yaml
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.storage_mcap import Channel, McapWriter, write_channel, write_string
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_typestore

STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
METADATA_VERSION = 9  # what rosbag2 on Jazzy writes


class _JazzyMcapWriter(McapWriter):
    """rosbags' mcap storage, each channel described as Jazzy's recorder describes it: the publishers' QoS and the
    type's hash (RIHS01, the one in metadata.yaml); rosbags writes only the QoS."""

    def add_connection(self, connection, offered_qos_profiles: str) -> None:
        metadata = BytesIO()
        for key, value in (('offered_qos_profiles', offered_qos_profiles), ('topic_type_hash', connection.digest)):
            write_string(metadata, key)
            write_string(metadata, value)
        self.channels.append(Channel(connection.id, connection.msgtype, connection.topic,
                                     connection.ext.serialization_format, metadata.getvalue()))
        self.channel_stats[connection.id] = 0
        write_channel(self.chunk.bio, self.channels[-1], self.schemas)


class _JazzyWriter(Writer):
    STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _JazzyMcapWriter}


def qualified(topic: str) -> str:
    """'/ardrone/imu' for 'ardrone/imu' or '/ardrone/imu': the name rosbag2 and ROS use."""
    return '/' + topic.lstrip('/')


class BagError(ValueError):
    """A bag that cannot be read or written; the message names the bag and what is wrong with it."""


@dataclass(frozen=True)
class BagMessage:
    """One recorded message, still serialised."""
    topic: str
    msgtype: str
    timestamp: int  # ns, when the recorder received it
    data: bytes     # CDR, as rmw serialises it


class Bag:
    """A rosbag2 bag opened for reading: topics (name -> type), start and end (ns), messages in time order."""

    def __init__(self, path: str | Path, topics: Iterable[str] | None = None):
        self.path = Path(path)
        self._reader = self._open()
        known = {qualified(c.topic): c.msgtype for c in self._reader.connections}
        wanted = set(known) if topics is None else {qualified(t) for t in topics}
        missing = wanted - set(known)
        if missing:
            self.close()
            raise BagError(f'{self.path}: no topic {", ".join(sorted(missing))} in the bag '
                           f'(it has {", ".join(sorted(known))})')
        for topic in sorted(wanted):
            if known[topic] not in TYPESTORE.fielddefs:
                self.close()
                raise BagError(f'{self.path}: topic {topic} has type {known[topic]}, which ROS 2 Jazzy does not know')
        self.topics = {t: known[t] for t in sorted(wanted)}
        self.start, self.end = self._reader.start_time, self._reader.end_time
        self.counts = {qualified(c.topic): c.msgcount for c in self._reader.connections
                       if qualified(c.topic) in wanted}
        self.qos = {qualified(c.topic): list(getattr(c.ext, 'offered_qos_profiles', []))
                    for c in self._reader.connections if qualified(c.topic) in wanted}

    def _open(self) -> Reader:
        if not self.path.is_dir():
            raise BagError(f'{self.path}: not a bag folder (a rosbag2 bag is a folder with metadata.yaml)')
        if not (self.path / 'metadata.yaml').is_file():
            raise BagError(f'{self.path}: missing metadata.yaml (a recording that did not close; '
                           f'`ros2 bag reindex` can rebuild it)')
        reader = Reader(self.path)
        try:
            reader.open()
        except (ReaderError, OSError, KeyError, ValueError) as exc:
            raise BagError(f'{self.path}: cannot open: {exc}') from exc
        return reader

    def __enter__(self) -> Bag:
        return self

    def __exit__(self, *_) -> None:
        self.close()

    def close(self) -> None:
        """Close the bag."""
        if self._reader is not None:
            self._reader.close()
            self._reader = None

    @property
    def duration(self) -> float:
        """Seconds from the first message to the last."""
        return max(self.end - self.start, 0) * 1e-9

    def messages(self, start_offset: float = 0.0) -> Iterator[BagMessage]:
        """The selected topics' messages from start_offset seconds after the bag's start, in time order."""
        connections = [c for c in self._reader.connections if qualified(c.topic) in self.topics]
        begin = self.start + int(start_offset * 1e9)
        try:
            for connection, timestamp, data in self._reader.messages(connections=connections, start=begin):
                yield BagMessage(qualified(connection.topic), connection.msgtype, timestamp, bytes(data))
        except (ReaderError, OSError, ValueError, KeyError) as exc:
            raise BagError(f'{self.path}: unreadable after {self.path.name} started: {exc} (truncated storage?)') \
                from exc


def decode(message: BagMessage):
    """The message as rosbags' Python dataclass (no rclpy needed); BagError if the bytes do not parse."""
    try:
        return TYPESTORE.deserialize_cdr(message.data, message.msgtype)
    except (SerdeError, AssertionError, IndexError, ValueError, struct.error) as exc:
        raise BagError(f'a {message.msgtype} message on {message.topic} does not parse: {exc}') from exc


def offered_qos(profiles) -> list[Qos]:
    """The publishers' QoS profiles (rclpy's, of each endpoint) as rosbag2 stores them per topic."""
    def span(duration) -> QosTime:
        return QosTime(*divmod(duration.nanoseconds, 1_000_000_000))
    return [Qos(QosHistory[p.history.name], p.depth, QosReliability[p.reliability.name],
                QosDurability[p.durability.name], span(p.deadline), span(p.lifespan), QosLiveliness[p.liveliness.name],
                span(p.liveliness_lease_duration), p.avoid_ros_namespace_conventions) for p in profiles]


class BagWriter:
    """A new bag being written (mcap by default, or sqlite3): a topic is added when the recorder subscribes to it
    (with its publishers' QoS; listed even if no message comes) or when its first message is written. Closed, it is
    named and described as Jazzy's recorder names it: <bag>_0.mcap, ros_distro jazzy, each mcap channel with its
    type's hash."""

    def __init__(self, path: str | Path, storage: str = 'mcap'):
        if storage not in STORAGES:
            raise BagError(f'storage {storage!r}: expected one of {", ".join(STORAGES)}')
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._writer = _JazzyWriter(self.path, version=METADATA_VERSION, storage_plugin=STORAGES[storage])
            self._writer.open()
        except (WriterError, OSError) as exc:
            raise BagError(f'{self.path}: cannot create: {exc}') from exc
        self._connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self.refused: dict[str, str] = {}  # topic -> why it is not recorded

    def add_topic(self, topic: str, msgtype: str, qos: list[Qos] | tuple = ()) -> bool:
        """List topic with its type and offered QoS; False (and the topic in refused) for a type Jazzy does not
        know."""
        topic = qualified(topic)
        if topic in self._connections:
            return True
        if msgtype not in TYPESTORE.fielddefs:
            self.refused[topic] = f'unknown type {msgtype}'
            return False
        self._connections[topic] = self._writer.add_connection(topic, msgtype, typestore=TYPESTORE,
                                                               offered_qos_profiles=list(qos))
        self.counts[topic] = 0
        return True

    def write(self, topic: str, msgtype: str, data: bytes, timestamp: int) -> bool:
        """Append one serialised message; False (and the topic in refused) for a type Jazzy does not know."""
        topic = qualified(topic)
        if topic not in self._connections and not self.add_topic(topic, msgtype):
            return False
        self._writer.write(self._connections[topic], timestamp, data)
        self.counts[topic] += 1
        return True

    def close(self) -> None:
        """Close the bag and name its files and distribution as Jazzy's recorder does."""
        self._writer.close()
        self._name_as_rosbag2()

    def _name_as_rosbag2(self) -> None:
        """rosbags names the storage file <bag>.mcap and the distribution 'rosbags'; Jazzy's recorder writes
        <bag>_0.mcap (the first split) and 'jazzy'."""
        meta_path = self.path / 'metadata.yaml'
        meta = yaml.safe_load(meta_path.read_text())
        info = meta['rosbag2_bagfile_information']
        renamed = {}
        for name in info['relative_file_paths']:
            stem, _, suffix = name.partition('.')
            renamed[name] = f'{stem}_0.{suffix}'
            (self.path / name).rename(self.path / renamed[name])
        info['relative_file_paths'] = [renamed[n] for n in info['relative_file_paths']]
        for entry in info['files']:
            entry['path'] = renamed[entry['path']]
        info['ros_distro'] = 'jazzy'
        meta_path.write_text(yaml.safe_dump(meta, sort_keys=False))
