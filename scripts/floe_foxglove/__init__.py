"""floe's message set in Foxglove: one mapping (mapping.py) from the LCM
channels to Foxglove channels, used by `floe export --mcap` (export.py, to an
MCAP file) and `floe foxglove` (bridge.py, to the Foxglove SDK's WebSocket
server). The JSON schemas of the LCM types and lcm-gen's Python classes are
generated at build time into the build tree (gen_schemas.py, run by CMake)."""
