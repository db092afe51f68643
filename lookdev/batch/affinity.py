"""The order a batch's items are handed to workers: by affinity to what each worker has loaded, so the work stays
balanced while each worker loads few environments and meshes and compiles few programs."""

from __future__ import annotations

from typing import Sequence


def _shared_prefix(a: tuple, b: tuple) -> int:
    n = 0
    for x, y in zip(a, b):
        if x != y:
            break
        n += 1
    return n


class AffinityQueue:
    """Hands out the items of a batch to workers one at a time, by affinity key (a tuple, most significant part
    first; items come in an order where neighbours share keys).

    - A worker's first item opens the largest group (items sharing the key's first part) that no other worker
      has opened, so workers start on different environments.
    - After that a worker takes the item that shares the longest key prefix with the last one it took, nearest
      to it in the batch's order: it keeps its environment, then its mesh, then its program.
    - A worker whose groups are done takes over the largest group left, from its far end (the group's owner
      works from the near end), so no worker idles while another has a queue.
    """

    def __init__(self, keys: Sequence[tuple], workers: int):
        self.keys = [tuple(k) for k in keys]
        self.left = list(range(len(self.keys)))
        self.last: list[int | None] = [None] * workers

    def _group(self, i: int):
        return self.keys[i][:1]

    def _take(self, worker: int, i: int) -> int:
        self.left.remove(i)
        self.last[worker] = i
        return i

    def next_for(self, worker: int) -> int | None:
        if not self.left:
            return None
        if not any(self.keys[i] for i in self.left):           # no affinity: in order
            return self._take(worker, self.left[0])
        last = self.last[worker]
        if last is not None:
            best = max(_shared_prefix(self.keys[last], self.keys[i]) for i in self.left)
            if best > 0:
                near = min((i for i in self.left if _shared_prefix(self.keys[last], self.keys[i]) == best),
                           key=lambda i: abs(i - last))
                return self._take(worker, near)
        sizes: dict[tuple, list[int]] = {}
        for i in self.left:
            sizes.setdefault(self._group(i), []).append(i)
        if last is None:
            opened = {self._group(i) for i in self.last if i is not None}
            fresh = [g for g in sizes if g not in opened]
            if fresh:
                group = max(fresh, key=lambda g: len(sizes[g]))
                return self._take(worker, sizes[group][0])
        group = max(sizes, key=lambda g: len(sizes[g]))
        return self._take(worker, sizes[group][-1])
