"""The live bridge's buffer between the LCM receive thread and the converter
(bridge.py): bounded whatever the converter's speed, so a slow or starved
bridge drops messages instead of growing, and the receive thread never waits
for the converter.

Two kinds of channel:
  - latest-wins (the default; states, plans, maps, ticks): at most one
    pending message per channel; a newer one replaces it (the replaced one is
    counted as dropped) and keeps its place in the line, so a fast channel
    cannot starve a slow one;
  - keep-all (events, samples, process status: every message carries
    something a viewer would miss): pending in arrival order, at most
    `max_kept` of them; past that the oldest is dropped (counted).
Keep-all messages are handed out first. Which channels keep all is decided by
`keep_all(channel, data)` (bridge.py: by the message's LCM type)."""
import collections
import threading


class RelayQueue:
    def __init__(self, keep_all=lambda channel, data: False, max_kept=1000, max_channels=1000):
        self._keep_all = keep_all
        self._max_kept = max_kept
        self._max_channels = max_channels
        self._cv = threading.Condition(threading.Lock())
        self._kept = collections.deque()      # (channel, data), keep-all channels
        self._line = collections.deque()      # latest-wins channels with a pending message
        self._latest = {}                     # channel -> its pending message
        self._closed = False
        self.received = 0
        self.dropped = collections.Counter()  # channel -> messages dropped here

    def put(self, channel, data):
        """Adds a message; never blocks longer than the lock is held by get()."""
        keep = self._keep_all(channel, data)
        with self._cv:
            self.received += 1
            if keep:
                if len(self._kept) >= self._max_kept:
                    self.dropped[self._kept.popleft()[0]] += 1
                self._kept.append((channel, data))
            elif channel in self._latest:
                self._latest[channel] = data
                self.dropped[channel] += 1
            elif len(self._line) >= self._max_channels:
                self.dropped[channel] += 1
            else:
                self._latest[channel] = data
                self._line.append(channel)
            self._cv.notify()

    def get(self, timeout=None):
        """The next (channel, data); None after `timeout` seconds without one or once closed."""
        with self._cv:
            if not self._kept and not self._line and not self._closed:
                self._cv.wait(timeout)
            if self._kept:
                return self._kept.popleft()
            if self._line:
                channel = self._line.popleft()
                return channel, self._latest.pop(channel)
            return None

    def close(self):
        with self._cv:
            self._closed = True
            self._cv.notify_all()

    def pending(self):
        with self._cv:
            return len(self._kept) + len(self._line)

    def total_dropped(self):
        with self._cv:
            return sum(self.dropped.values())
