//! Closest names by edit distance: the hints that error messages give for a mistyped joint or
//! bone name.

/// The `n` candidates nearest to `name` by edit distance (case-insensitive), nearest first.
pub fn closest<'a>(name: &str, candidates: &[&'a str], n: usize) -> Vec<&'a str> {
    let name = name.to_lowercase();
    let mut scored: Vec<(usize, &str)> = candidates
        .iter()
        .map(|c| (edit_distance(&name, &c.to_lowercase()), *c))
        .collect();
    scored.sort();
    scored.dedup_by_key(|s| s.1);
    scored.into_iter().take(n).map(|s| s.1).collect()
}

/// The Levenshtein distance between `a` and `b`, in characters.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_names_rank_by_edit_distance() {
        let names = ["upper_arm.L", "upper_arm.R", "forearm.L", "head"];
        assert_eq!(
            closest("uper_arm.L", &names, 2),
            vec!["upper_arm.L", "upper_arm.R"]
        );
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
