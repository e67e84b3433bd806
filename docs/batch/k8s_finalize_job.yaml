# Finalizes the dataset of k8s_indexed_job.yaml once every shard is complete: checks every
# shard and table, writes manifest.json and _SUCCESS. It mounts the same claim
# (k8s_data_claim.yaml), so it sees the shards' files. Exit 2 (a shard missing, or not a run
# directory) will not mend on retry.
#
#   kubectl wait --for=condition=complete job/rotorfault-training-grid --timeout=2h
#   kubectl apply -f docs/batch/k8s_finalize_job.yaml
#   kubectl logs -f job/rotorfault-training-grid-finalize
apiVersion: batch/v1
kind: Job
metadata:
  name: rotorfault-training-grid-finalize
spec:
  backoffLimit: 2
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes:
          operator: In
          values: [2]
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: finalize
          image: registry.example.org/rotorfault:latest   # the image of the shard job
          command: ["rotorfault", "finalize", "/data/out/training_grid"]
          # Finalize holds the derived tables' case-by-quantity matrix: about 60 kB per case
          # (the 5,784-case training grid: under 512 Mi; 10,000 cases: 600 Mi). Raise the
          # request with the campaign, or add --no-derived to the command.
          resources:
            requests: { cpu: "1", memory: 1Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: rotorfault-data
