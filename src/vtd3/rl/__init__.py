"""What TD3 training needs: the vision-in-the-loop env, the reward, PD guidance, the training."""
