"""Per-rater queues: which items each rater sees, in which order, and A/B sides.

Balanced: the items fewest raters have been given go first, ties broken at random; A/B pairs
are shown new-first in half of a queue, so position never tells which clip is which. A queue
is a pure function of the store's seed, the experiment, the rater and what others were given
before, so a restarted server deals the same queues.
"""

from __future__ import annotations

import random

from lfo.review import sql


def deal(items: list[int], queued: set[int], counts: dict[int, int], target: int, key: str,
         ab: bool) -> list[tuple[int, int]]:
    """The (item, swapped) entries to append to a queue holding ``queued`` to reach ``target`` items.

    Args:
        items: the experiment's item ids, in id order.
        queued: the items already in this rater's queue.
        counts: how many raters have been given each item.
        target: the queue's length when complete.
        key: seeds the shuffles (store seed, experiment, rater, queue length).
        ab: whether the items are A/B pairs (then about half are shown swapped).
    """
    if len(queued) >= target:
        return []
    rng = random.Random(key)
    missing = [i for i in items if i not in queued]
    rng.shuffle(missing)
    missing.sort(key=lambda i: counts.get(i, 0))
    chosen = missing[: target - len(queued)]
    rng.shuffle(chosen)
    flags = [k % 2 for k in range(len(chosen))]
    rng.shuffle(flags)
    return [(item, int(ab and flag)) for item, flag in zip(chosen, flags)]


def queue_length(n_items: int, per_rater: int | None) -> int:
    """Items in a complete queue: every item, or ``per_rater`` of them."""
    return n_items if per_rater is None else min(per_rater, n_items)


def fill(db: sql.Connection, seed: int, rater_id: int, exp_id: int, kind: str, per_rater: int | None) -> None:
    """Append what the rater's queue lacks (inside the caller's write transaction)."""
    items = sql.item_ids(db, exp_id)
    queued = sql.queued_item_ids(db, rater_id, exp_id)
    target = queue_length(len(items), per_rater)
    if len(queued) >= target:
        return
    key = f"lfo.review:{seed}:{exp_id}:{rater_id}:{len(queued)}"
    entries = deal(items, queued, sql.queue_counts(db, exp_id), target, key, kind == "ab")
    start = sql.next_position(db, rater_id, exp_id)
    sql.insert_queue(db, [(rater_id, exp_id, item, start + k, swapped) for k, (item, swapped) in enumerate(entries)])
