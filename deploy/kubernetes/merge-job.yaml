# The merge of soar-sweep's shards into /results/merged (results.csv there is byte for byte the
# unsharded sweep's). Apply it after `kubectl wait --for=condition=complete job/soar-sweep`;
# `soar merge` exits 1, naming the first missing cases, if a shard is incomplete.
apiVersion: batch/v1
kind: Job
metadata:
  name: soar-merge
spec:
  backoffLimit: 2
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes:
          containerName: soar
          operator: In
          values: [2, 3]
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: soar
          image: soar:latest
          command: ["sh", "-c", "exec soar merge /results/shard-* --out /results/merged"]
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: soar-results
