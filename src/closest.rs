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

/// The edit distance between `a` and `b` in which swapping two neighbouring characters is one
/// edit, as a typo is (optimal string alignment): `gird` is 1 from `grid`.
pub(crate) fn typo_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    // Three rows: two back, one back, this one.
    let mut rows = [
        vec![0; b.len() + 1],
        (0..=b.len()).collect(),
        vec![0; b.len() + 1],
    ];
    for i in 1..=a.len() {
        rows[2][0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (rows[1][j - 1] + cost)
                .min(rows[1][j] + 1)
                .min(rows[2][j - 1] + 1);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(rows[0][j - 2] + 1);
            }
            rows[2][j] = d;
        }
        rows.rotate_left(1);
    }
    rows[1][b.len()]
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
        assert_eq!(typo_distance("kitten", "sitting"), 3);
        assert_eq!(typo_distance("gird", "grid"), 1);
        assert_eq!(typo_distance("", "yaw"), 3);
        assert_eq!(typo_distance("yew", "yaw"), 1);
    }
}
