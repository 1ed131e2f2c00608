//! The derived values as configuration: TOML tables under a user's config (`layer`) and the
//! same as config lines to save (`kinecorr robot inspect`).

use super::Derived;

impl Derived {
    /// The derived keys as config lines a user may save and edit: the task config's and the
    /// retargeting config's (they parse to [`Self::task_toml`] and [`Self::retarget_toml`]).
    pub fn config_lines(&self) -> (String, String) {
        let quoted = |v: &[String]| {
            v.iter()
                .map(|n| format!("{n:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let feet: Vec<String> = self.legs.iter().flat_map(|l| l.feet.clone()).collect();
        let mut task = format!(
            "[physics]\nground_contact = [{}]\n\n[physics.gains]\n",
            quoted(&feet)
        );
        for (name, g) in &self.gains {
            task += &format!("{name:?} = {{ kp = {:?}, kd = {:?} }}\n", g.kp, g.kd);
        }
        task += &format!(
            "\n[termination]\nmin_base_height = {:?}\n",
            self.min_base_height
        );
        let left = &self.legs[0];
        let mut retarget = format!(
            "[calibration]\nrobot_leg = [{}]\nrobot_base_height = {:?}\n\n[calibration.robot_rest]\n",
            quoted(&[left.hip.clone(), left.ankle.clone()]),
            self.base_height
        );
        for (name, v) in &self.rest {
            retarget += &format!("{name:?} = {v:?}\n");
        }
        (task, retarget)
    }

    /// The task config's derived keys: `physics.gains`, `physics.ground_contact`,
    /// `termination.min_base_height`.
    pub fn task_toml(&self) -> toml::Table {
        let mut gains = toml::Table::new();
        for (name, g) in &self.gains {
            let mut t = toml::Table::new();
            t.insert("kp".into(), g.kp.into());
            t.insert("kd".into(), g.kd.into());
            gains.insert(name.clone(), t.into());
        }
        let contact: Vec<toml::Value> = self
            .legs
            .iter()
            .flat_map(|l| &l.feet)
            .map(|n| toml::Value::from(n.as_str()))
            .collect();
        let mut physics = toml::Table::new();
        physics.insert("ground_contact".into(), contact.into());
        physics.insert("gains".into(), gains.into());
        let mut termination = toml::Table::new();
        termination.insert("min_base_height".into(), self.min_base_height.into());
        let mut out = toml::Table::new();
        out.insert("physics".into(), physics.into());
        out.insert("termination".into(), termination.into());
        out
    }

    /// The retargeting config's derived keys: `calibration.robot_leg`, `.robot_base_height`,
    /// `.robot_rest`.
    pub fn retarget_toml(&self) -> toml::Table {
        let mut cal = toml::Table::new();
        let left = &self.legs[0];
        cal.insert(
            "robot_leg".into(),
            vec![
                toml::Value::from(left.hip.as_str()),
                toml::Value::from(left.ankle.as_str()),
            ]
            .into(),
        );
        cal.insert("robot_base_height".into(), self.base_height.into());
        let rest: toml::Table = self
            .rest
            .iter()
            .map(|(k, v)| (k.clone(), toml::Value::from(*v)))
            .collect();
        cal.insert("robot_rest".into(), rest.into());
        let mut out = toml::Table::new();
        out.insert("calibration".into(), cal.into());
        out
    }
}

/// Tables a config replaces whole rather than key by key: a user's gains or rest pose are the
/// whole of them (a pattern `HIP` must not lose to a derived exact name).
const WHOLE: [[&str; 2]; 2] = [["physics", "gains"], ["calibration", "robot_rest"]];

/// `over` laid on `base` key by key (tables merged, other values replaced), except the tables of
/// [`WHOLE`], which `over` replaces whole where it has them.
pub fn layer(base: &toml::Table, over: &toml::Table) -> toml::Table {
    let mut out = base.clone();
    for [section, key] in WHOLE {
        if let (Some(toml::Value::Table(o)), Some(toml::Value::Table(b))) =
            (over.get(section), out.get_mut(section))
            && o.contains_key(key)
        {
            b.remove(key);
        }
    }
    merge(&mut out, over);
    out
}

fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}
