SkillProgress[] progress
