//! The shard of a cluster array task, read from the environment its scheduler sets
//! (`soar sweep --shard auto`).
//!
//! | scheduler | index | count |
//! | --- | --- | --- |
//! | SLURM job array | (`SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN`) / `SLURM_ARRAY_TASK_STEP` | `SLURM_ARRAY_TASK_COUNT` |
//! | Kubernetes Indexed Job | `JOB_COMPLETION_INDEX` | `--of N` (the Job's `completions`; Kubernetes does not export it) |
//! | AWS Batch array job | `AWS_BATCH_JOB_ARRAY_INDEX` | `AWS_BATCH_JOB_ARRAY_SIZE` |
//!
//! SLURM numbers the tasks of `--array=MIN-MAX:STEP` by their own index values (`--array=1-7:2`
//! runs 1, 3, 5, 7) and sets `SLURM_ARRAY_TASK_MIN`, `_MAX`, `_STEP` and `_COUNT` for every task
//! (SLURM's job array documentation), so the 0-based shard is the task's position in that
//! range. An array that is not one such range (`--array=1,2,9`) has no position that every task
//! agrees on: it is refused when `MIN + (COUNT − 1)·STEP ≠ MAX` or `ID − MIN` is not a multiple
//! of `STEP`. Kubernetes' `JOB_COMPLETION_INDEX` and AWS Batch's `AWS_BATCH_JOB_ARRAY_INDEX` are
//! 0-based already.
//!
//! [`shard_from_environment`] takes the lookup as a closure, so it is tested without touching
//! the process environment; the CLI passes `|name| std::env::var(name).ok()`.

use crate::sweep::Shard;
use soar_scenario::ScenarioError;

/// The variables [`shard_from_environment`] reads, in the order they are listed in its errors.
pub const ARRAY_VARIABLES: [&str; 8] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
    "AWS_BATCH_JOB_ARRAY_SIZE",
];

/// Which scheduler's variables gave the shard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArraySource {
    /// A SLURM job array (`SLURM_ARRAY_TASK_*`).
    Slurm,
    /// A Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`, count from `--of`).
    Kubernetes,
    /// An AWS Batch array job (`AWS_BATCH_JOB_ARRAY_*`).
    AwsBatch,
}

impl ArraySource {
    /// The scheduler and the variables read, for the line a sweep prints.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Slurm => "SLURM job array (SLURM_ARRAY_TASK_ID, _MIN, _STEP, _COUNT)",
            Self::Kubernetes => "Kubernetes Indexed Job (JOB_COMPLETION_INDEX, count from --of)",
            Self::AwsBatch => {
                "AWS Batch array job (AWS_BATCH_JOB_ARRAY_INDEX, AWS_BATCH_JOB_ARRAY_SIZE)"
            }
        }
    }
}

/// The shard of this array task, from the variables `lookup` returns (`None` for an unset
/// variable), and which scheduler set them. `of` is `--of N`: the count of a Kubernetes Indexed
/// Job, and for the others a check (it must equal the count the scheduler gives).
///
/// # Errors
/// No scheduler's index is set (the message lists the variables looked for), more than one is,
/// a value is not a non-negative integer, the index is not below the count, a SLURM array is not
/// one `MIN-MAX:STEP` range, a Kubernetes index comes without `--of`, or `--of` disagrees with
/// the scheduler's count. Each error names the variables and their values.
pub fn shard_from_environment(
    lookup: impl Fn(&str) -> Option<String>,
    of: Option<usize>,
) -> Result<(Shard, ArraySource), ScenarioError> {
    let set = |name: &str| lookup(name).filter(|v| !v.trim().is_empty());
    let mut sources = Vec::new();
    if set("SLURM_ARRAY_TASK_ID").is_some() {
        sources.push(ArraySource::Slurm);
    }
    if set("JOB_COMPLETION_INDEX").is_some() {
        sources.push(ArraySource::Kubernetes);
    }
    if set("AWS_BATCH_JOB_ARRAY_INDEX").is_some() {
        sources.push(ArraySource::AwsBatch);
    }
    let source = match sources.as_slice() {
        [] => {
            return Err(refusal(format!(
                "no array task index in the environment (looked for {}); run inside a SLURM job \
                 array, a Kubernetes Indexed Job or an AWS Batch array job, or give --shard I --of N",
                ARRAY_VARIABLES.join(", ")
            )));
        }
        [one] => *one,
        several => {
            let names: Vec<&str> = several.iter().map(|s| index_variable(*s)).collect();
            return Err(refusal(format!(
                "more than one scheduler's array index is set ({}); unset the stray ones or give \
                 --shard I --of N",
                names.join(", ")
            )));
        }
    };
    let number = |name: &str| -> Result<Option<usize>, ScenarioError> {
        match set(name) {
            None => Ok(None),
            Some(text) => text
                .trim()
                .parse::<usize>()
                .map(Some)
                .map_err(|_| refusal(format!("{name}={text:?} is not a non-negative integer"))),
        }
    };
    let required = |name: &str| -> Result<usize, ScenarioError> {
        number(name)?.ok_or_else(|| {
            refusal(format!(
                "{} is set but {name} is not",
                index_variable(source)
            ))
        })
    };
    let (index, count, count_name) = match source {
        ArraySource::Slurm => {
            let id = required("SLURM_ARRAY_TASK_ID")?;
            let min = required("SLURM_ARRAY_TASK_MIN")?;
            let count = required("SLURM_ARRAY_TASK_COUNT")?;
            let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
            let max = number("SLURM_ARRAY_TASK_MAX")?;
            let values = format!(
                "SLURM_ARRAY_TASK_ID={id}, _MIN={min}, _MAX={}, _STEP={step}, _COUNT={count}",
                max.map_or("unset".to_owned(), |m| m.to_string())
            );
            let regular = step > 0
                && count > 0
                && id >= min
                && (id - min) % step == 0
                && max.is_none_or(|max| Some(max) == min.checked_add((count - 1) * step));
            if !regular {
                return Err(refusal(format!(
                    "the SLURM array is not one range MIN-MAX:STEP ({values}); submit it as \
                     --array=0-{}",
                    count.max(1) - 1
                )));
            }
            ((id - min) / step, count, "SLURM_ARRAY_TASK_COUNT")
        }
        ArraySource::Kubernetes => {
            let index = required("JOB_COMPLETION_INDEX")?;
            let count = of.ok_or_else(|| {
                refusal(format!(
                    "JOB_COMPLETION_INDEX={index} is set but Kubernetes does not export the \
                     number of completions: give it as --of N (the Job's spec.completions)"
                ))
            })?;
            (index, count, "--of")
        }
        ArraySource::AwsBatch => (
            required("AWS_BATCH_JOB_ARRAY_INDEX")?,
            required("AWS_BATCH_JOB_ARRAY_SIZE")?,
            "AWS_BATCH_JOB_ARRAY_SIZE",
        ),
    };
    if let Some(of) = of
        && source != ArraySource::Kubernetes
        && of != count
    {
        return Err(refusal(format!(
            "--of {of} disagrees with {count_name}={count}; leave --of out or make them agree"
        )));
    }
    if index >= count {
        return Err(refusal(format!(
            "the index from {} is {index}, not below the count {count_name}={count}",
            index_variable(source)
        )));
    }
    Ok((Shard::new(index, count)?, source))
}

fn index_variable(source: ArraySource) -> &'static str {
    match source {
        ArraySource::Slurm => "SLURM_ARRAY_TASK_ID",
        ArraySource::Kubernetes => "JOB_COMPLETION_INDEX",
        ArraySource::AwsBatch => "AWS_BATCH_JOB_ARRAY_INDEX",
    }
}

fn refusal(message: String) -> ScenarioError {
    ScenarioError::invalid("--shard", "", format!("auto: {message}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name| {
            pairs
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| (*v).to_owned())
        }
    }

    fn shard(
        pairs: &[(&str, &str)],
        of: Option<usize>,
    ) -> Result<(usize, usize, ArraySource), String> {
        shard_from_environment(env(pairs), of)
            .map(|(s, source)| (s.index, s.count, source))
            .map_err(|e| e.to_string())
    }

    fn slurm(
        id: &str,
        min: &str,
        max: &str,
        step: &str,
        count: &str,
    ) -> Vec<(&'static str, String)> {
        vec![
            ("SLURM_ARRAY_TASK_ID", id.to_owned()),
            ("SLURM_ARRAY_TASK_MIN", min.to_owned()),
            ("SLURM_ARRAY_TASK_MAX", max.to_owned()),
            ("SLURM_ARRAY_TASK_STEP", step.to_owned()),
            ("SLURM_ARRAY_TASK_COUNT", count.to_owned()),
        ]
    }

    fn slurm_shard(
        id: &str,
        min: &str,
        max: &str,
        step: &str,
        count: &str,
    ) -> Result<(usize, usize, ArraySource), String> {
        let owned = slurm(id, min, max, step, count);
        let pairs: Vec<(&str, &str)> = owned.iter().map(|(n, v)| (*n, v.as_str())).collect();
        shard(&pairs, None)
    }

    #[test]
    fn slurm_positions_count_from_the_minimum_by_the_step() {
        // --array=0-3: the index is the task id.
        assert_eq!(
            slurm_shard("2", "0", "3", "1", "4"),
            Ok((2, 4, ArraySource::Slurm))
        );
        // --array=1-4: 1-based ids, shards 0..4.
        assert_eq!(
            slurm_shard("1", "1", "4", "1", "4"),
            Ok((0, 4, ArraySource::Slurm))
        );
        assert_eq!(
            slurm_shard("4", "1", "4", "1", "4"),
            Ok((3, 4, ArraySource::Slurm))
        );
        // --array=1-7:2 runs 1, 3, 5, 7: task 5 is the third.
        assert_eq!(
            slurm_shard("5", "1", "7", "2", "4"),
            Ok((2, 4, ArraySource::Slurm))
        );
        // --array=10-40:10, task 40 is the last of four.
        assert_eq!(
            slurm_shard("40", "10", "40", "10", "4"),
            Ok((3, 4, ArraySource::Slurm))
        );
    }

    #[test]
    fn slurm_arrays_that_are_not_one_range_are_refused() {
        // --array=1,2,9: MIN 1, MAX 9, COUNT 3 is not MIN + 2·STEP for any shared STEP.
        let error = slurm_shard("2", "1", "9", "1", "3").unwrap_err();
        assert!(error.contains("not one range"), "{error}");
        assert!(error.contains("SLURM_ARRAY_TASK_ID=2"), "{error}");
        // An id between the steps.
        assert!(slurm_shard("4", "1", "7", "2", "4").is_err());
        // An id below the minimum, a zero step, a zero count.
        assert!(slurm_shard("0", "1", "4", "1", "4").is_err());
        assert!(slurm_shard("1", "1", "4", "0", "4").is_err());
        assert!(slurm_shard("1", "1", "1", "1", "0").is_err());
    }

    #[test]
    fn slurm_without_max_and_step_takes_a_unit_step() {
        let pairs = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(shard(&pairs, None), Ok((3, 4, ArraySource::Slurm)));
        let error = shard(
            &[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_MIN", "0")],
            None,
        )
        .unwrap_err();
        assert!(error.contains("SLURM_ARRAY_TASK_COUNT is not"), "{error}");
    }

    #[test]
    fn kubernetes_takes_its_count_from_of() {
        let pairs = [("JOB_COMPLETION_INDEX", "3")];
        assert_eq!(shard(&pairs, Some(4)), Ok((3, 4, ArraySource::Kubernetes)));
        let error = shard(&pairs, None).unwrap_err();
        assert!(error.contains("--of N"), "{error}");
        let error = shard(&pairs, Some(3)).unwrap_err();
        assert!(error.contains("not below the count --of=3"), "{error}");
    }

    #[test]
    fn aws_batch_reads_index_and_size() {
        let pairs = [
            ("AWS_BATCH_JOB_ARRAY_INDEX", "0"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "10"),
        ];
        assert_eq!(shard(&pairs, None), Ok((0, 10, ArraySource::AwsBatch)));
        assert_eq!(shard(&pairs, Some(10)), Ok((0, 10, ArraySource::AwsBatch)));
        let error = shard(&pairs, Some(4)).unwrap_err();
        assert!(
            error.contains("--of 4 disagrees with AWS_BATCH_JOB_ARRAY_SIZE=10"),
            "{error}"
        );
        let error = shard(
            &[
                ("AWS_BATCH_JOB_ARRAY_INDEX", "10"),
                ("AWS_BATCH_JOB_ARRAY_SIZE", "10"),
            ],
            None,
        )
        .unwrap_err();
        assert!(error.contains("not below"), "{error}");
    }

    #[test]
    fn nothing_set_names_every_variable_looked_for() {
        let error = shard(&[], None).unwrap_err();
        for name in ARRAY_VARIABLES {
            assert!(error.contains(name), "{name} missing from: {error}");
        }
        assert!(error.starts_with("--shard: auto: "), "{error}");
        // An empty value counts as unset (a shell's `export VAR=`).
        assert!(shard(&[("JOB_COMPLETION_INDEX", "")], Some(4)).is_err());
    }

    #[test]
    fn non_numbers_and_several_sources_are_refused() {
        let error = shard(&[("JOB_COMPLETION_INDEX", "two")], Some(4)).unwrap_err();
        assert!(
            error.contains("JOB_COMPLETION_INDEX=\"two\" is not a non-negative integer"),
            "{error}"
        );
        assert!(shard(&[("JOB_COMPLETION_INDEX", "-1")], Some(4)).is_err());
        let error = shard(
            &[
                ("JOB_COMPLETION_INDEX", "1"),
                ("AWS_BATCH_JOB_ARRAY_INDEX", "1"),
                ("AWS_BATCH_JOB_ARRAY_SIZE", "4"),
            ],
            Some(4),
        )
        .unwrap_err();
        assert!(error.contains("more than one"), "{error}");
        assert!(
            error.contains("JOB_COMPLETION_INDEX, AWS_BATCH_JOB_ARRAY_INDEX"),
            "{error}"
        );
    }
}
