#!/usr/bin/env bash
# Runs a command without CAP_NET_RAW when run as root. Aravis then receives GigE Vision streams
# through ordinary sockets: its packet socket, which it uses when it may, receives nothing on the
# loopback interface where the fake camera of the tests sends.
if [ "$(id -u)" -eq 0 ] && command -v setpriv >/dev/null; then
    exec setpriv --bounding-set=-net_raw "$@"
fi
exec "$@"
