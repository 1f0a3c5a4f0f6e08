"""A sweep on Ray: one task per shard, the rows joined in the driver.

    python examples/ray_sweep.py my-sweep.toml --shards 8 [--address ray://head:10001] [--out results.csv]

Without --address it starts a local Ray instance (``ray.init()``); with it the
same script runs on a cluster, each worker needing the ``formation`` package
(``pip install ./crates/formation-py``) and the sweep file at the same path.
The joined table is exactly the ``results.csv`` that ``formation sweep`` writes
for the whole sweep, bit for bit.
"""

import argparse

import ray

import formation


@ray.remote
def run_shard(path: str, shard: int, shards: int) -> str:
    """One shard of the sweep as results.csv text (each run single-threaded)."""
    return formation.sweep_csv(path, shard=(shard, shards), jobs=1)


def sweep_on_ray(path: str, shards: int) -> str:
    """The whole sweep's results.csv text, one Ray task per shard."""
    parts = ray.get([run_shard.remote(path, i, shards) for i in range(1, shards + 1)])
    return formation.merge_csv(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", help="the sweep file")
    parser.add_argument("--shards", type=int, default=4, help="Ray tasks, one shard each")
    parser.add_argument("--address", help="a Ray cluster's address (default: a local instance)")
    parser.add_argument("--out", help="write the table here (default: print it)")
    args = parser.parse_args()
    ray.init(address=args.address)
    table = sweep_on_ray(args.sweep, args.shards)
    ray.shutdown()
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(table)
    else:
        print(table, end="")


if __name__ == "__main__":
    main()
