"""What a bag of this package looks like on disk: the rosbag2 metadata version and how the writer cuts chunks.

Plain constants with no imports, shared by the writer, the reader's metadata check, the recorder and
``frictiondamper record``'s ``--help``, none of which then needs the others loaded.
"""

__all__ = ["DEFAULT_CHUNK_SIZE", "DEFAULT_RECORD_CHUNK_DURATION", "METADATA_VERSION"]

#: rosbag2 metadata version of Jazzy.
METADATA_VERSION = 9
#: Uncompressed bytes of messages per MCAP chunk.
DEFAULT_CHUNK_SIZE = 1024 * 1024
#: A recorder's chunks also end after this much log time [s] (the size alone holds ~5 s of a 51.2 kHz stream).
DEFAULT_RECORD_CHUNK_DURATION = 1.0
