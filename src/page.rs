//! The replay page of a run (crate [`replay`]): the scenario's robot, controller model,
//! obstacles and contact, with the outcome's trace.

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::simulate::Outcome;

impl Scenario {
    /// The replay scene of `outcome` (a run of this scenario), titled `title`, and the
    /// warnings about what it could not draw (robot meshes missing or unreadable). The
    /// run's setup is rebuilt for its method and contact (with contact exactly when the
    /// run had it), so the page's chosen points and `C_true` are the controller's at
    /// each recorded configuration.
    ///
    /// # Errors
    /// As the setup of [`Scenario::simulate`]; [`Error::Replay`] when a frame's solve or
    /// contact, or an obstacle mesh, fails.
    pub fn replay_scene(
        &self,
        outcome: &Outcome,
        title: &str,
    ) -> Result<(replay::Scene, Vec<String>)> {
        self.replay_scene_with(self.replay_geometry()?, outcome, title)
    }

    /// What the replay page draws that does not depend on a run (the robot's and the
    /// obstacles' shapes and meshes): build it beside the simulation, then give it to
    /// [`Scenario::replay_scene_with`].
    ///
    /// # Errors
    /// An obstacle that does not build, or whose mesh does not read ([`Error::Replay`]).
    pub fn replay_geometry(&self) -> Result<replay::run::Geometry> {
        let obstacles = self.obstacle_list()?;
        replay::run::Geometry::new(&self.robot, &self.chain, &obstacles).map_err(|source| {
            Error::Replay {
                file: self.name(),
                source: Box::new(source),
            }
        })
    }

    /// [`Scenario::replay_scene`] with the page's geometry built before
    /// ([`Scenario::replay_geometry`]).
    ///
    /// # Errors
    /// As [`Scenario::replay_scene`].
    pub fn replay_scene_with(
        &self,
        geometry: replay::run::Geometry,
        outcome: &Outcome,
        title: &str,
    ) -> Result<(replay::Scene, Vec<String>)> {
        let setup = self.setup(
            Some(outcome.method),
            1.0,
            Some(outcome.summary.contact.is_some()),
        )?;
        let obstacles = self.obstacle_list()?;
        let trace = &outcome.trace;
        let run = replay::Run {
            title,
            robot: &self.robot,
            model: &setup.model,
            obstacles: &obstacles,
            contact: setup.contact.as_ref(),
            object: setup.object.is_some(),
            tracked: &outcome.points,
            forces: &outcome.forces,
            recording: replay::Recording {
                time: &trace.time,
                q: &trace.q,
                v: &trace.v,
                displacement: &trace.displacement,
                contact_force: &trace.contact_force,
            },
        };
        replay::run::scene_with(geometry, &run).map_err(|source| Error::Replay {
            file: self.name(),
            source: Box::new(source),
        })
    }

    /// The replay page of `outcome` as HTML (see [`Scenario::replay_scene`]).
    ///
    /// # Errors
    /// As [`Scenario::replay_scene`].
    pub fn replay_html(&self, outcome: &Outcome, title: &str) -> Result<String> {
        let (scene, _) = self.replay_scene(outcome, title)?;
        replay::html(&scene).map_err(|source| Error::Replay {
            file: self.name(),
            source: Box::new(source),
        })
    }
}
