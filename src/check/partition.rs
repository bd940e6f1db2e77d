//! Which cases run: a name filter, then one share of a partition.

use super::manifest::Case;

/// Which share of the cases to run (for splitting a suite across CI machines).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partition {
    /// Case `i` (in manifest order, after filtering) runs in part `i mod n`.
    Count {
        /// 1-based part.
        k: u32,
        /// Number of parts.
        n: u32,
    },
    /// A case runs in part `hash(name) mod n`: stable when cases are added or removed.
    Hash {
        /// 1-based part.
        k: u32,
        /// Number of parts.
        n: u32,
    },
}

/// A partition that is not `hash:K/N` or `count:K/N` with 1 ≤ K ≤ N.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("partition {0:?} must be hash:K/N or count:K/N with 1 <= K <= N")]
pub struct PartitionError(pub String);

impl std::str::FromStr for Partition {
    type Err = PartitionError;
    fn from_str(s: &str) -> Result<Self, PartitionError> {
        let bad = || PartitionError(s.to_string());
        let (kind, rest) = s.split_once(':').ok_or_else(bad)?;
        let (k, n) = rest.split_once('/').ok_or_else(bad)?;
        let (k, n): (u32, u32) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        match kind {
            "hash" => Ok(Partition::Hash { k, n }),
            "count" => Ok(Partition::Count { k, n }),
            _ => Err(bad()),
        }
    }
}

/// FNV-1a, a fixed hash so partitions agree across machines and versions.
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The cases to run: those whose name contains `filter`, then the partition's share.
pub fn select_cases<'a>(
    cases: &'a [Case],
    filter: Option<&str>,
    partition: Option<Partition>,
) -> Vec<&'a Case> {
    cases
        .iter()
        .filter(|c| filter.is_none_or(|f| c.name.contains(f)))
        .enumerate()
        .filter(|(i, c)| match partition {
            None => true,
            Some(Partition::Count { k, n }) => (*i as u64 % n as u64) == (k - 1) as u64,
            Some(Partition::Hash { k, n }) => fnv1a(&c.name) % n as u64 == (k - 1) as u64,
        })
        .map(|(_, c)| c)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cases(n: usize) -> Vec<Case> {
        (0..n)
            .map(|i| Case {
                name: format!("case-{i}"),
                model: "m.glb".into(),
                pose: None,
                golden: format!("g{i}.png").into(),
                ..Default::default()
            })
            .collect()
    }

    #[test]
    fn partitions_cover_every_case_exactly_once() {
        let all = cases(37);
        for n in [1u32, 2, 3, 5] {
            for make in [
                |k, n| Partition::Hash { k, n },
                |k, n| Partition::Count { k, n },
            ] {
                let mut seen: Vec<&str> = (1..=n)
                    .flat_map(|k| select_cases(&all, None, Some(make(k, n))))
                    .map(|c| c.name.as_str())
                    .collect();
                seen.sort();
                let mut expected: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
                expected.sort();
                assert_eq!(seen, expected, "n = {n}");
            }
        }
        assert_eq!(
            select_cases(&all, Some("case-3"), None).len(),
            8,
            "case-3 and case-30..36"
        );
        for bad in ["hash:0/2", "count:3/2", "hash:1", "size:1/2"] {
            assert_eq!(
                bad.parse::<Partition>(),
                Err(PartitionError(bad.to_string())),
                "{bad}"
            );
        }
        assert_eq!(
            "hash:2/3".parse::<Partition>(),
            Ok(Partition::Hash { k: 2, n: 3 })
        );
    }
}
